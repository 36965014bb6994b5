// sonarmap-rig: sweeps an HC-SR04 ultrasonic sensor on a hobby servo and streams
// "angle,distance" lines over serial ("sonarmap rig protocol v1", see ../README.md).
//
// Board: Arduino Uno or any ATmega328P at 16 MHz (8 MHz works too: the timer maths uses F_CPU).
// No libraries: Debian's Arduino AVR core ships no Servo library, so the servo pulse is made
// here with Timer1. That takes analogWrite() away from pins 9 and 10, which are TRIG and ECHO.

// ---- Settings: change these to match your wiring and servo ---------------------------------

#define TRIG_PIN 9    // HC-SR04 TRIG
#define ECHO_PIN 10   // HC-SR04 ECHO
#define SERVO_PIN 6   // servo signal: any pin but 0 and 1 (serial); Timer1's interrupts drive it

#define SERVO_MIN_US 544   // pulse width at 0 degrees
#define SERVO_MAX_US 2400  // pulse width at 180 degrees. Narrow the range if the servo strains
                           // (buzzes) at an end; swap the two if the map comes out mirrored

#define DEFAULT_STEP_DEG 1     // degrees per move; the "step N" command changes it (1-30)
#define DEFAULT_SETTLE_MS 40   // wait after each move before pinging; "settle N" sets it (5-1000)
#define MAX_CM 400             // range limit: a longer echo, or none, is reported as "-"
#define BAUD 115200

// Wait before the first ping after power-up: the servo may start anywhere and needs time to
// swing to 0 degrees.
#define STARTUP_MS 600

// Shortest time from one trigger to the next. The HC-SR04 datasheet advises at least 60 ms,
// so that a late echo of one ping is not heard as the echo of the next. Enforcing the full
// 60 ms would override any settle time shorter than that, so the settle time sets the pace and
// this is only a floor: long enough that the sensor has finished its own ~38 ms "no echo" pulse
// and can accept a new trigger. With the defaults (40 ms settle, plus the echo time) pings are
// about 45-66 ms apart. For strict datasheet spacing, send "settle 60" or raise this to 60.
#define MIN_PING_INTERVAL_MS 45

// Extra time allowed beyond the round trip at MAX_CM: the sensor raises ECHO only after it has
// sent its 40 kHz burst (about half a millisecond after the trigger).
#define ECHO_MARGIN_US 2000

#define PROTOCOL_VERSION "1.0"
#define LINE_MAX 32  // longest command line accepted; longer lines are rejected, not truncated

// ---- Derived constants ------------------------------------------------------------------------

// Round trip to MAX_CM and back at 343 m/s = 0.0343 cm/us: 2 * MAX_CM / 0.0343 us.
// For 400 cm that is 23324 us; with the margin the ping gives up after about 25 ms.
const unsigned long ECHO_TIMEOUT_US = 2UL * MAX_CM * 10000UL / 343UL + ECHO_MARGIN_US;

// Timer1 runs at F_CPU / 8: 2 ticks per microsecond at 16 MHz, so one 20 ms servo frame
// (50 Hz) is 40000 ticks, which fits the 16-bit counter.
const uint16_t TICKS_PER_US = F_CPU / 8 / 1000000UL;
const uint16_t FRAME_TICKS = 20000U * TICKS_PER_US;

// ---- State ------------------------------------------------------------------------------------

int angle = 0;            // where the servo has been told to go, in degrees
int direction = 1;        // +1 sweeping up towards 180, -1 down towards 0
unsigned int stepDeg = DEFAULT_STEP_DEG;
unsigned int settleMs = DEFAULT_SETTLE_MS;
unsigned long sweepCount = 1;  // number of the sweep in progress; reported when it ends
bool paused = false;

unsigned long movedAtMs;     // when the servo was last moved
bool starting = true;        // no move yet: wait STARTUP_MS rather than the settle time
unsigned long lastPingMs;    // when the last trigger was sent

char line[LINE_MAX + 1];     // the command being received
uint8_t lineLen = 0;
bool lineTooLong = false;    // set when a line overflows; cleared at its end

// The servo pin's output register and bit, looked up once so the interrupts are short.
volatile uint8_t *servoPort;
uint8_t servoMask;

// ---- Servo: Timer1 makes a 50 Hz frame, the interrupts shape the pulse ----------------------
//
// Timer1 counts in fast PWM mode 14 with TOP = ICR1 (one 20 ms frame). The overflow interrupt
// (at TOP, i.e. the start of each frame) raises the pin, and the compare-A interrupt lowers it
// OCR1A + 1 ticks later. In this mode OCR1A is double-buffered by the hardware and takes effect
// only at the start of a frame, so changing the angle never produces a short or doubled pulse.
// Other interrupts (millis, serial) can delay an edge by a few microseconds, well under one
// degree (about 10 us per degree), which hobby servos ignore.

ISR(TIMER1_OVF_vect) { *servoPort |= servoMask; }
ISR(TIMER1_COMPA_vect) { *servoPort &= ~servoMask; }

void servoWrite(int degrees) {
  // Signed, so that swapping SERVO_MIN_US and SERVO_MAX_US reverses the servo.
  long us = SERVO_MIN_US + (long)(SERVO_MAX_US - SERVO_MIN_US) * degrees / 180;
  uint16_t ticks = us * TICKS_PER_US - 1;
  // A 16-bit timer register is written through a shared temporary byte; keep interrupts out.
  uint8_t sreg = SREG;
  cli();
  OCR1A = ticks;
  SREG = sreg;
}

void servoBegin(int degrees) {
  pinMode(SERVO_PIN, OUTPUT);
  digitalWrite(SERVO_PIN, LOW);
  servoPort = portOutputRegister(digitalPinToPort(SERVO_PIN));
  servoMask = digitalPinToBitMask(SERVO_PIN);

  // Replace the core's Timer1 set-up (8-bit PWM for analogWrite) entirely.
  TCCR1B = 0;                             // stop the timer while configuring it
  TCCR1A = _BV(WGM11);                    // mode 14 (WGM13:0 = 1110); OC1A/OC1B pins unused
  ICR1 = FRAME_TICKS - 1;
  TCNT1 = 0;
  servoWrite(degrees);
  TIFR1 = _BV(TOV1) | _BV(OCF1A);         // drop any stale flags
  TIMSK1 = _BV(TOIE1) | _BV(OCIE1A);
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS11);  // mode 14, clock / 8: start
}

void moveTo(int degrees) {
  angle = degrees;
  servoWrite(degrees);
  movedAtMs = millis();
  starting = false;
}

// ---- Sensor -----------------------------------------------------------------------------------

// One ping. Returns the distance in tenths of a cm, or 0 for no echo (timeout or beyond MAX_CM).
unsigned long pingTenths() {
  digitalWrite(TRIG_PIN, LOW);
  delayMicroseconds(2);
  digitalWrite(TRIG_PIN, HIGH);   // a 10 us pulse starts a measurement
  delayMicroseconds(10);
  digitalWrite(TRIG_PIN, LOW);
  lastPingMs = millis();

  // pulseInLong, not pulseIn: pulseIn times the echo by counting loop turns, so every interrupt
  // (millis, serial, the servo timer) taken during the echo makes the distance read short.
  // pulseInLong uses micros() and stays exact with interrupts on. Both return 0 on timeout,
  // and the timeout keeps a missed echo from stalling the sweep (the default would be 1 s).
  unsigned long us = pulseInLong(ECHO_PIN, HIGH, ECHO_TIMEOUT_US);
  if (us == 0) return 0;

  // cm = us * 0.0343 / 2, so tenths = us * 343 / 2000, rounded; integer maths avoids floats.
  // us is at most ECHO_TIMEOUT_US (~25000), so us * 343 fits easily in 32 bits.
  unsigned long tenths = (us * 343UL + 1000UL) / 2000UL;
  if (tenths == 0 || tenths > MAX_CM * 10UL) return 0;
  return tenths;
}

// ---- Output: every message is one line ending in a bare LF (println would send CR LF) -------

void endLine() { Serial.write('\n'); }

void sendHello() {
  Serial.print(F("#sonarmap-rig," PROTOCOL_VERSION ",step="));
  Serial.print(stepDeg);
  Serial.print(F(",settle_ms="));
  Serial.print(settleMs);
  Serial.print(F(",max_cm="));
  Serial.print(MAX_CM);
  Serial.print(F(",baud="));
  Serial.print(BAUD);
  endLine();
}

void sendReading(int degrees, unsigned long tenths) {
  Serial.print(degrees);
  Serial.write(',');
  if (tenths == 0) {
    Serial.write('-');
  } else {
    Serial.print(tenths / 10);    // 1234 tenths -> "123.4"
    Serial.write('.');
    Serial.print(tenths % 10);
  }
  endLine();
}

void sendAck(const __FlashStringHelper *what) {
  Serial.print(F("#ack,"));
  Serial.print(what);
  endLine();
}

void sendAckValue(const __FlashStringHelper *what, unsigned int value) {
  Serial.print(F("#ack,"));
  Serial.print(what);
  Serial.write(',');
  Serial.print(value);
  endLine();
}

void sendError(const __FlashStringHelper *reason) {
  Serial.print(F("#err,"));
  Serial.print(reason);
  endLine();
}

// ---- Commands ---------------------------------------------------------------------------------

// Parses a plain decimal number of 1-4 digits (enough for every valid value, and no overflow).
bool parseNumber(const char *s, unsigned int *out) {
  unsigned int value = 0;
  uint8_t digits = 0;
  for (; *s; s++) {
    if (*s < '0' || *s > '9' || ++digits > 4) return false;
    value = value * 10 + (*s - '0');
  }
  if (digits == 0) return false;
  *out = value;
  return true;
}

bool isSpace(char c) { return c == ' ' || c == '\t'; }

// Handles one complete command line (already lower-cased, without its line end).
void runCommand(char *s) {
  while (isSpace(*s)) s++;
  char *end = s + strlen(s);
  while (end > s && isSpace(end[-1])) *--end = '\0';
  if (*s == '\0') return;  // blank lines are ignored

  // Split "word argument" at the first space; the argument may be empty.
  char *arg = s;
  while (*arg && !isSpace(*arg)) arg++;
  if (*arg) {
    *arg++ = '\0';
    while (isSpace(*arg)) arg++;
  }
  bool hasArg = *arg != '\0';
  unsigned int n;

  if (strcmp(s, "pause") == 0 || strcmp(s, "resume") == 0 || strcmp(s, "hello") == 0) {
    if (hasArg) {
      sendError(F("unexpected argument"));
    } else if (s[0] == 'p') {
      paused = true;
      sendAck(F("pause"));
    } else if (s[0] == 'r') {
      // The servo held its angle while paused, so the next reading needs no extra settling.
      paused = false;
      sendAck(F("resume"));
    } else {
      sendHello();  // the hello line is the acknowledgement
    }
  } else if (strcmp(s, "step") == 0) {
    if (parseNumber(arg, &n) && n >= 1 && n <= 30) {
      stepDeg = n;  // used from the next move on
      sendAckValue(F("step"), n);
    } else {
      sendError(F("step must be 1-30"));
    }
  } else if (strcmp(s, "settle") == 0) {
    if (parseNumber(arg, &n) && n >= 5 && n <= 1000) {
      settleMs = n;  // also applies to the wait in progress
      sendAckValue(F("settle"), n);
    } else {
      sendError(F("settle must be 5-1000"));
    }
  } else {
    sendError(F("unknown command"));
  }
}

// Reads whatever has arrived without waiting for more, so the sweep never blocks on the host.
// A line ends at CR or LF; the empty "line" between the CR and LF of a CRLF is ignored.
void pollCommands() {
  while (Serial.available() > 0) {
    char c = Serial.read();
    if (c == '\n' || c == '\r') {
      if (lineTooLong) {
        sendError(F("line too long"));
      } else {
        line[lineLen] = '\0';
        runCommand(line);
      }
      lineLen = 0;
      lineTooLong = false;
    } else if (lineLen < LINE_MAX) {
      line[lineLen++] = (c >= 'A' && c <= 'Z') ? c + ('a' - 'A') : c;  // case-insensitive
    } else {
      lineTooLong = true;  // keep discarding until the line ends, then reject it once
    }
  }
}

// ---- Sweep ------------------------------------------------------------------------------------

// After the reading at an end (180 going up, 0 going down): report the sweep and turn round.
// Then move one step, clamped so that every sweep ends exactly at 0 and 180 whatever the step.
void advance() {
  if ((direction > 0 && angle >= 180) || (direction < 0 && angle <= 0)) {
    Serial.print(F("#sweep,"));
    Serial.print(sweepCount++);
    endLine();
    direction = -direction;
  }
  int next = angle + direction * (int)stepDeg;
  if (next > 180) next = 180;
  if (next < 0) next = 0;
  moveTo(next);
}

void setup() {
  pinMode(TRIG_PIN, OUTPUT);
  digitalWrite(TRIG_PIN, LOW);
  pinMode(ECHO_PIN, INPUT);
  servoBegin(0);
  Serial.begin(BAUD);

  angle = 0;
  movedAtMs = millis();
  lastPingMs = movedAtMs - MIN_PING_INTERVAL_MS;
  sendHello();
}

void loop() {
  pollCommands();
  if (paused) return;  // the servo keeps its last pulse width, so it holds its angle

  // Not time yet: return, so loop() keeps polling for commands while the servo settles.
  unsigned long now = millis();
  if (now - movedAtMs < (starting ? STARTUP_MS : settleMs)) return;
  if (now - lastPingMs < MIN_PING_INTERVAL_MS) return;

  sendReading(angle, pingTenths());
  advance();
}
