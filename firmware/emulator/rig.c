// rig.c: the sonarmap rig's hardware around the real firmware, on an emulated Arduino Uno.
//
// Runs the compiled sketch (target/firmware/sonarmap-rig.ino.elf) in simavr as an ATmega328P at
// 16 MHz and plays the parts soldered to it, so CI tests the firmware that is flashed, not a
// model of it:
//
// - the servo on D6 (PORTD6): the width of each pulse sets where the servo turns to
//   (SERVO_MIN_US at 0 deg .. SERVO_MAX_US at 180 deg, as the sketch's defaults); it slews there
//   at SERVO_DEG_PER_S from SERVO_START_DEG;
// - the HC-SR04 on TRIG D9 (PORTB1) and ECHO D10 (PORTB2): a trigger pulse of at least 10 us,
//   while the sensor is idle, starts a ping when it ends; ECHO rises ECHO_DELAY_US later and stays
//   high for the round trip 2 d / 343 m/s, d being the range the beam hears at the servo's
//   angle in the scene (scene.c), or NO_ECHO_US when it hears nothing;
// - the USB-serial line: every byte the UART sends is captured with its simulated time, and the
//   host's commands (a plan file) are written to the UART's receive line at 115200 baud.
//
// One fix to the emulator itself (see timer1_ocr below): simavr 1.6 never applies a new OCR1A in
// Timer1's mode 14, so the servo would never move.
//
// All timing is the simulated cycle counter; the host's clock only measures how fast the
// emulation runs. Outputs: the capture as a sonarmap recording v1 (what the page's Download
// recording writes, so `sonarmap analyze` and the page's fake serial port replay it), and an
// events file of what the hardware saw (every ping's angle and true range, every command sent)
// for tests/firmware.rs to hold the firmware's lines against.
//
// usage: rig FIRMWARE.elf SCENE.shapes PLAN CAPTURE EVENTS
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <avr_ioport.h>
#include <avr_timer.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_irq.h>

#include "scene.h"

#define F_CPU 16000000UL
#define CYCLES_PER_US (F_CPU / 1000000UL)

// The servo: a hobby micro servo (SG90-like, 0.1 s per 60 deg at 4.8 V), calibrated as the
// sketch's SERVO_MIN_US/SERVO_MAX_US. Pulses outside 400-2600 us are ignored, as servos do.
#define SERVO_MIN_US 544.0
#define SERVO_MAX_US 2400.0
#define SERVO_DEG_PER_S 600.0
#define SERVO_START_DEG 90.0

// The HC-SR04: after the trigger it sends its 40 kHz burst, then raises ECHO.
#define TRIGGER_MIN_US 10.0
#define ECHO_DELAY_US 450.0
#define NO_ECHO_US 38000.0
#define SOUND_CM_PER_US 0.0343

// The serial line: 8N1 at 115200 baud is 10 bits a byte.
#define BAUD 115200UL
#define CYCLES_PER_BYTE (F_CPU * 10UL / BAUD)

#define PLAN_MAX 64
#define LINE_MAX_BYTES 4096

struct plan_entry {
  char on[64];          // the line the rig must send first ("start": the reset); a trailing '*' matches a prefix
  double delay_ms;      // then wait this long
  char command[64];     // and send this (an LF is added); empty for the stop entry
};

struct buffer {
  char *data;
  size_t len, cap;
};

static struct {
  avr_t *avr;
  struct scene scene;
  FILE *events;

  // Servo.
  uint64_t servo_rise;       // cycle of the pulse's rising edge
  int servo_high;
  double servo_width_us;     // the last pulse's width
  double servo_target_deg;   // where the last pulse told the servo to go
  double servo_deg;          // where it is at servo_at
  uint64_t servo_at;
  uint64_t frames;
  uint64_t last_rise;
  double period_min_us, period_max_us;
  double logged_width_us;

  // Sensor.
  uint64_t trig_rise;
  int trig_high;
  int busy;                  // a ping is in flight: further triggers are ignored
  double echo_us;
  avr_irq_t *echo_irq;
  uint64_t pings, ignored;

  // Serial.
  avr_irq_t *uart_in;
  int uart_xoff;
  char line[LINE_MAX_BYTES];
  size_t line_len;
  struct buffer chunks;      // the capture's chunk lines
  char hello[LINE_MAX_BYTES];
  uint64_t lines;
  char outgoing[128];        // the command being sent, and how far
  size_t out_len, out_pos;

  // Plan.
  struct plan_entry plan[PLAN_MAX];
  size_t plan_len, plan_next;
  int plan_armed;            // the next entry is waiting for its line
  struct plan_entry stop;
  double limit_s;
  int stopping, done;
} R;

static void die(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("rig: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  exit(2);
}

static double now_ms(void) { return (double)R.avr->cycle / (CYCLES_PER_US * 1000.0); }

static void push(struct buffer *b, const char *s, size_t n) {
  if (b->len + n + 1 > b->cap) {
    b->cap = (b->len + n + 1) * 2;
    b->data = realloc(b->data, b->cap);
    if (!b->data) die("out of memory");
  }
  memcpy(b->data + b->len, s, n);
  b->len += n;
  b->data[b->len] = '\0';
}

// A time in ms as the recording writes it: at most 3 decimals, no trailing zeros.
static void format_ms(char *out, size_t n, double ms) {
  snprintf(out, n, "%.3f", ms);
  char *dot = strchr(out, '.');
  if (dot) {
    char *end = out + strlen(out) - 1;
    while (end > dot && *end == '0') *end-- = '\0';
    if (end == dot) *end = '\0';
  }
}

// ---- Servo ---------------------------------------------------------------------------------

// Moves the servo on to `cycle` at its slew rate.
static void servo_advance(uint64_t cycle) {
  double dt_s = (double)(cycle - R.servo_at) / F_CPU;
  double gap = R.servo_target_deg - R.servo_deg, reach = SERVO_DEG_PER_S * dt_s;
  R.servo_deg = fabs(gap) <= reach ? R.servo_target_deg : R.servo_deg + (gap > 0 ? reach : -reach);
  R.servo_at = cycle;
}

static void servo_pin(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq, (void)param;
  uint64_t c = R.avr->cycle;
  if (value && !R.servo_high) {
    if (R.frames > 0) {
      double period = (double)(c - R.last_rise) / CYCLES_PER_US;
      if (R.frames == 1 || period < R.period_min_us) R.period_min_us = period;
      if (R.frames == 1 || period > R.period_max_us) R.period_max_us = period;
    }
    R.last_rise = c;
    R.servo_rise = c;
    R.frames++;
  } else if (!value && R.servo_high) {
    double width = (double)(c - R.servo_rise) / CYCLES_PER_US;
    if (width >= 400.0 && width <= 2600.0) {
      servo_advance(c);
      R.servo_width_us = width;
      double deg = (width - SERVO_MIN_US) * 180.0 / (SERVO_MAX_US - SERVO_MIN_US);
      R.servo_target_deg = deg < 0 ? 0 : deg > 180 ? 180 : deg;
      if (fabs(width - R.logged_width_us) > 1.0) {
        fprintf(R.events, "servo %.3f %.1f %.3f\n", now_ms(), width, R.servo_target_deg);
        R.logged_width_us = width;
      }
    }
  }
  R.servo_high = value != 0;
}

// simavr 1.6 (Debian's) maps Timer1's WGM mode 14 (fast PWM, TOP = ICR1) to its "pwm" kind with
// TOP = ICR1, and in that kind a write to OCR1A only raises the timer's PWM0 IRQ: the compare
// time stays the one computed when the timer started (later simavr versions update it). On the
// ATmega328P, OCR1A is double-buffered in this mode and takes effect at the next TOP. simavr
// arms each frame's compare-A event from comp_cycles when the frame starts, so setting
// comp_cycles when OCR1A is written gives exactly the chip's behaviour: this frame keeps its
// pulse, the next one has the new width.
static avr_timer_t *timer1;

static void timer1_ocr(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq, (void)param;
  if (timer1->wgm_op_mode_kind != avr_timer_wgm_pwm || timer1->mode.top != avr_timer_wgm_reg_icr) return;
  if (value <= timer1->tov_top) timer1->comp[AVR_TIMER_COMPA].comp_cycles = timer1->cs_div_value * (value + 1);
}

static void fix_timer1(void) {
  for (avr_io_t *io = R.avr->io_port; io; io = io->next) {
    if (io->irq_ioctl_get == AVR_IOCTL_TIMER_GETIRQ('1')) timer1 = (avr_timer_t *)io;
  }
  if (!timer1) die("simavr has no Timer1 on this atmega328p");
  avr_irq_register_notify(avr_io_getirq(R.avr, AVR_IOCTL_TIMER_GETIRQ('1'), TIMER_IRQ_OUT_PWM0), timer1_ocr, NULL);
}

// ---- Sensor --------------------------------------------------------------------------------

static avr_cycle_count_t echo_fall(avr_t *avr, avr_cycle_count_t when, void *param) {
  (void)avr, (void)when, (void)param;
  avr_raise_irq(R.echo_irq, 0);
  R.busy = 0;
  return 0;
}

static avr_cycle_count_t echo_rise(avr_t *avr, avr_cycle_count_t when, void *param) {
  (void)when, (void)param;
  avr_raise_irq(R.echo_irq, 1);
  avr_cycle_timer_register(avr, (avr_cycle_count_t)llround(R.echo_us * CYCLES_PER_US), echo_fall, NULL);
  return 0;
}

static void trig_pin(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq, (void)param;
  uint64_t c = R.avr->cycle;
  if (value && !R.trig_high) {
    R.trig_rise = c;
  } else if (!value && R.trig_high) {
    double width = (double)(c - R.trig_rise) / CYCLES_PER_US;
    if (width < TRIGGER_MIN_US || R.busy) {
      fprintf(R.events, "ignored %.3f %s %.2f\n", now_ms(), R.busy ? "busy" : "short", width);
      R.ignored++;
    } else {
      servo_advance(c);
      double range = scene_range(&R.scene, R.servo_deg);
      R.echo_us = range < 0 ? NO_ECHO_US : 2.0 * range / SOUND_CM_PER_US;
      R.busy = 1;
      R.pings++;
      if (range < 0) {
        fprintf(R.events, "ping %.3f %.17g %.17g %.2f - %.1f\n", now_ms(), R.servo_deg, R.servo_target_deg,
                width, R.echo_us);
      } else {
        fprintf(R.events, "ping %.3f %.17g %.17g %.2f %.17g %.1f\n", now_ms(), R.servo_deg, R.servo_target_deg,
                width, range, R.echo_us);
      }
      avr_cycle_timer_register(R.avr, (avr_cycle_count_t)llround(ECHO_DELAY_US * CYCLES_PER_US), echo_rise, NULL);
    }
  }
  R.trig_high = value != 0;
}

// ---- Serial: the host's side ---------------------------------------------------------------

static int line_matches(const char *pattern, const char *line) {
  size_t n = strlen(pattern);
  if (n > 0 && pattern[n - 1] == '*') return strncmp(pattern, line, n - 1) == 0;
  return strcmp(pattern, line) == 0;
}

static avr_cycle_count_t send_byte(avr_t *avr, avr_cycle_count_t when, void *param) {
  (void)avr, (void)param;
  if (R.out_pos >= R.out_len) return 0;
  if (!R.uart_xoff) avr_raise_irq(R.uart_in, (uint8_t)R.outgoing[R.out_pos++]);
  return R.out_pos < R.out_len ? when + CYCLES_PER_BYTE : 0;
}

static void arm_next(void);

static avr_cycle_count_t plan_fire(avr_t *avr, avr_cycle_count_t when, void *param) {
  (void)when, (void)param;
  if (R.stopping) {
    R.done = 1;
    return 0;
  }
  const struct plan_entry *e = &R.plan[R.plan_next++];
  fprintf(R.events, "send %.3f %s\n", now_ms(), e->command);
  R.out_len = (size_t)snprintf(R.outgoing, sizeof R.outgoing, "%s\n", e->command);
  R.out_pos = 0;
  avr_cycle_timer_register(avr, 1, send_byte, NULL);
  arm_next();
  return 0;
}

static void schedule(double delay_ms) {
  avr_cycle_timer_register(R.avr, 1 + (avr_cycle_count_t)llround(delay_ms * CYCLES_PER_US * 1000.0), plan_fire, NULL);
  R.plan_armed = 0;
}

// Arms the next entry of the plan (or the stop), firing it at once if it waits for the reset.
static void arm_next(void) {
  if (R.plan_next >= R.plan_len) R.stopping = 1;
  const struct plan_entry *e = R.stopping ? &R.stop : &R.plan[R.plan_next];
  R.plan_armed = 1;
  if (strcmp(e->on, "start") == 0) schedule(e->delay_ms);
}

static void on_line(const char *line) {
  R.lines++;
  if (strncmp(line, "#sonarmap-rig,", 14) == 0 && !R.hello[0]) snprintf(R.hello, sizeof R.hello, "%s", line);
  if (!R.plan_armed) return;
  const struct plan_entry *e = R.stopping ? &R.stop : &R.plan[R.plan_next];
  if (line_matches(e->on, line)) schedule(e->delay_ms);
}

static void uart_out(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq, (void)param;
  if (R.line_len < sizeof R.line - 1) R.line[R.line_len++] = (char)value;
  if (value != '\n' && R.line_len < sizeof R.line - 1) return;
  // One chunk per line, timed at its last byte: a host reads it then. The recording's escapes.
  char head[48], ms[32];
  format_ms(ms, sizeof ms, now_ms());
  push(&R.chunks, head, (size_t)snprintf(head, sizeof head, "@%s ", ms));
  for (size_t i = 0; i < R.line_len; i++) {
    unsigned char b = (unsigned char)R.line[i];
    char esc[8];
    const char *s = esc;
    if (b == '\\') s = "\\\\";
    else if (b == '\t') s = "\\t";
    else if (b == '\r') s = "\\r";
    else if (b == '\n') s = "\\n";
    else if (b >= 0x20 && b <= 0x7e) esc[0] = (char)b, esc[1] = '\0';
    else snprintf(esc, sizeof esc, "\\x%02x", b);
    push(&R.chunks, s, strlen(s));
  }
  push(&R.chunks, "\n", 1);
  R.line[R.line_len - (R.line[R.line_len - 1] == '\n')] = '\0';
  R.line_len = 0;
  on_line(R.line);
}

static void uart_xon(avr_irq_t *irq, uint32_t value, void *param) { (void)irq, (void)value, (void)param, R.uart_xoff = 0; }
static void uart_xoff(avr_irq_t *irq, uint32_t value, void *param) { (void)irq, (void)value, (void)param, R.uart_xoff = 1; }

// ---- The plan ------------------------------------------------------------------------------

// The plan: what the host sends, in order, each after a line the rig sends (see plans/*.plan).
//   send ON DELAY_MS COMMAND...   after the line ON (exact; "x*" = starts with x; "start" =
//                                 the reset), wait DELAY_MS, then send COMMAND and an LF
//   stop ON DELAY_MS              once every command is sent: end the run after ON and DELAY_MS
//   limit SECONDS                 fail if the run has not ended after this much simulated time
static void read_plan(const char *path) {
  FILE *f = fopen(path, "r");
  if (!f) die("cannot open the plan %s: %s", path, strerror(errno));
  char line[256];
  int lineno = 0, have_stop = 0;
  R.limit_s = 120;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    line[strcspn(line, "\r\n")] = '\0';
    if (line[0] == '#' || line[0] == '\0') continue;
    char on[64];
    double delay;
    int used = 0;
    if (sscanf(line, "send %63s %lf %n", on, &delay, &used) == 2 && used > 0 && line[used]) {
      if (R.plan_len == PLAN_MAX) die("%s:%d: more than %d commands", path, lineno, PLAN_MAX);
      struct plan_entry *e = &R.plan[R.plan_len++];
      snprintf(e->on, sizeof e->on, "%s", on);
      e->delay_ms = delay;
      snprintf(e->command, sizeof e->command, "%s", line + used);
    } else if (sscanf(line, "stop %63s %lf", on, &delay) == 2) {
      snprintf(R.stop.on, sizeof R.stop.on, "%s", on);
      R.stop.delay_ms = delay;
      have_stop = 1;
    } else if (sscanf(line, "limit %lf", &R.limit_s) == 1 && R.limit_s > 0) {
    } else {
      die("%s:%d: cannot read \"%s\" (expected send ON DELAY_MS COMMAND, stop ON DELAY_MS or limit SECONDS)",
          path, lineno, line);
    }
  }
  fclose(f);
  if (!have_stop) die("%s: no stop line: the run would never end", path);
}

// ---- Main ----------------------------------------------------------------------------------

static void nap(avr_t *avr, avr_cycle_count_t how_long) {
  // The firmware never sleeps; if it did, simavr's default would usleep in real time. Time is
  // simulated here, so sleeping costs nothing.
  (void)avr, (void)how_long;
}

static double wall_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + t.tv_nsec / 1e9;
}

static void write_capture(const char *path) {
  FILE *f = fopen(path, "w");
  if (!f) die("cannot write the capture %s: %s", path, strerror(errno));
  fprintf(f, "# sonarmap recording v1\n# generator: sonarmap firmware harness (firmware/emulator/rig.c)\n");
  fprintf(f, "# source: emulated rig: simavr atmega328p 16 MHz, scene %s, 115200 baud\n", R.scene.name);
  fprintf(f, "# decoder: dialect=auto units=cm max-range=400 angle-offset=0 angle-direction=1 sweep-start=0 "
             "sweep-step=1 live=true\n");
  if (R.hello[0]) fprintf(f, "# hello: %s\n", R.hello);
  if (R.chunks.len) fwrite(R.chunks.data, 1, R.chunks.len, f);
  if (fclose(f) != 0) die("cannot write the capture %s: %s", path, strerror(errno));
}

int main(int argc, char **argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: %s FIRMWARE.elf SCENE.shapes PLAN CAPTURE EVENTS\n", argv[0]);
    return 2;
  }
  const char *elf = argv[1], *scene_path = argv[2], *plan_path = argv[3], *capture = argv[4], *events = argv[5];
  char error[512];
  if (scene_read(scene_path, &R.scene, error, sizeof error) != 0) die("%s", error);
  read_plan(plan_path);

  elf_firmware_t fw;
  memset(&fw, 0, sizeof fw);
  if (elf_read_firmware(elf, &fw) != 0) die("cannot read the firmware %s (build it with scripts/firmware-build)", elf);
  R.avr = avr_make_mcu_by_name("atmega328p");
  if (!R.avr) die("simavr does not know the atmega328p");
  avr_init(R.avr);
  avr_load_firmware(R.avr, &fw);
  R.avr->frequency = F_CPU;  // the ELF carries no .mmcu section: set the Uno's crystal
  R.avr->sleep = nap;

  R.events = fopen(events, "w");
  if (!R.events) die("cannot write the events %s: %s", events, strerror(errno));
  fprintf(R.events, "# sonarmap firmware harness events v1\n# scene %s from %s, plan %s\n", R.scene.name, scene_path,
          plan_path);
  fprintf(R.events, "# ping T_MS SERVO_DEG TARGET_DEG TRIGGER_US RANGE_CM|- ECHO_US; send T_MS COMMAND; "
                    "servo T_MS WIDTH_US TARGET_DEG; ignored T_MS busy|short TRIGGER_US\n");

  // No console echo of the UART, and no real-time naps when the firmware polls it.
  uint32_t flags = 0;
  avr_ioctl(R.avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
  avr_ioctl(R.avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);

  fix_timer1();
  avr_irq_register_notify(avr_io_getirq(R.avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 6), servo_pin, NULL);
  avr_irq_register_notify(avr_io_getirq(R.avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 1), trig_pin, NULL);
  R.echo_irq = avr_io_getirq(R.avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 2);
  avr_raise_irq(R.echo_irq, 0);
  avr_irq_register_notify(avr_io_getirq(R.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_out, NULL);
  avr_irq_register_notify(avr_io_getirq(R.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), uart_xon, NULL);
  avr_irq_register_notify(avr_io_getirq(R.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), uart_xoff, NULL);
  R.uart_in = avr_io_getirq(R.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);

  R.servo_deg = R.servo_target_deg = SERVO_START_DEG;
  arm_next();

  uint64_t limit = (uint64_t)(R.limit_s * F_CPU);
  double t0 = wall_s();
  int state = cpu_Running;
  while (!R.done && R.avr->cycle < limit && state != cpu_Done && state != cpu_Crashed) state = avr_run(R.avr);
  double wall = wall_s() - t0, sim = (double)R.avr->cycle / F_CPU;

  fprintf(R.events, "summary sim_s=%.3f wall_s=%.3f speed=%.2f pings=%llu ignored=%llu lines=%llu frames=%llu "
                    "period_us=%.1f..%.1f commands=%zu/%zu\n",
          sim, wall, sim / wall, (unsigned long long)R.pings, (unsigned long long)R.ignored,
          (unsigned long long)R.lines, (unsigned long long)R.frames, R.period_min_us, R.period_max_us, R.plan_next,
          R.plan_len);
  if (fclose(R.events) != 0) die("cannot write the events %s: %s", events, strerror(errno));
  write_capture(capture);
  fprintf(stderr, "rig: %s: %.1f s simulated in %.1f s (%.1fx real time), %llu pings, %llu lines, %zu of %zu commands\n",
          R.scene.name, sim, wall, sim / wall, (unsigned long long)R.pings, (unsigned long long)R.lines, R.plan_next,
          R.plan_len);
  if (state == cpu_Crashed) die("the firmware crashed at %.3f s (simavr state %d)", sim, state);
  if (!R.done) {
    const struct plan_entry *e = R.stopping ? &R.stop : &R.plan[R.plan_next];
    die("the run did not end within %.0f s of simulated time: still waiting for the line \"%s\" (capture: %s)",
        R.limit_s, e->on, capture);
  }
  return 0;
}
