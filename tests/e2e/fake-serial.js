// A fake `navigator.serial`, injected before the page's scripts (context.addInitScript). Tests
// drive it through `window.__fakeSerial`: choose what the chooser returns, feed bytes into the
// port's readable stream, raise non-fatal errors, unplug, and read what the page wrote.
(() => {
  const encoder = new TextEncoder();
  class FakePort extends EventTarget {
    constructor(info) {
      super();
      this.info = info;
      this.readable = null;
      this.writable = null;
      this.written = '';
      this.opened = false;
      this.openError = null;
      this.controller = null;
      this.baud = null;
      this.sentBytes = 0;
      this.sentHash = 0x811c9dc5;
    }
    getInfo() { return this.info; }
    async open(options) {
      if (this.openError) throw new DOMException(this.openError.message, this.openError.name);
      if (this.opened) throw new DOMException('The port is already open.', 'InvalidStateError');
      this.opened = true;
      this.baud = options.baudRate;
      this.bufferSize = options.bufferSize;
      this._newStream();
      const port = this;
      this.writable = new WritableStream({ write(chunk) { port.written += new TextDecoder().decode(chunk); } });
    }
    _newStream() {
      const port = this;
      this.readable = new ReadableStream({
        start(c) { port.controller = c; },
        cancel() { port.controller = null; },
      });
    }
    async close() {
      if ((this.readable && this.readable.locked) || (this.writable && this.writable.locked)) {
        throw new DOMException('Cannot close a locked stream', 'InvalidStateError');
      }
      this.opened = false;
      this.readable = null;
      this.writable = null;
    }
    // Test controls.
    feed(data) {
      if (!this.controller) throw new Error('port not open or not being read');
      const bytes = typeof data === 'string' ? encoder.encode(data) : new Uint8Array(data);
      // What was sent, as a count and a digest (FNV-1a, 32 bits): a long run's bytes are
      // checked against the recording without the port keeping them all.
      let h = this.sentHash;
      for (let i = 0; i < bytes.length; i += 1) h = Math.imul(h ^ bytes[i], 16777619) >>> 0;
      this.sentHash = h;
      this.sentBytes += bytes.length;
      this.controller.enqueue(bytes);
    }
    // Chunks fed but not yet read by the page (the stream's queue).
    backlog() {
      return this.controller ? Math.max(0, -this.controller.desiredSize + 1) : 0;
    }
    glitch(name) {
      const c = this.controller;
      this._newStream();
      c.error(new DOMException('A recoverable error', name));
    }
    unplug() {
      const c = this.controller;
      this.readable = null;
      c.error(new DOMException('The device has been lost.', 'NetworkError'));
      serial.dispatchEvent(new Event('disconnect'));
    }
    // The device comes back (the browser fires `connect` for a granted port).
    replug() {
      serial.dispatchEvent(new Event('connect'));
    }
    // Feeds `total` bytes in chunks of `chunk` from `make(offset, n)` without a round trip per
    // chunk (a test's flood or noise made in the page).
    feedMany(total, chunk, make) {
      for (let at = 0; at < total; at += chunk) this.feed(make(at, Math.min(chunk, total - at)));
    }
  }
  const serial = new EventTarget();
  serial.granted = [];
  serial.requests = [];
  serial.dismiss = false;
  serial.nextPort = null;
  serial.requestPort = async (options) => {
    serial.requests.push(options);
    if (serial.dismiss) throw new DOMException('No port selected by the user.', 'NotFoundError');
    const port = serial.nextPort || new FakePort({ usbVendorId: 0x2341, usbProductId: 0x0043 });
    serial.nextPort = null;
    if (!serial.granted.includes(port)) serial.granted.push(port);
    serial.port = port;
    return port;
  };
  serial.getPorts = async () => serial.granted;
  // A port granted before this page load (a reload keeps grants).
  if (sessionStorage.getItem('fake-serial-granted')) {
    const p = new FakePort({ usbVendorId: 0x1a86, usbProductId: 0x7523 });
    serial.granted.push(p);
    serial.port = p;
  }
  window.__fakeSerial = serial;
  window.__FakePort = FakePort;
  Object.defineProperty(Navigator.prototype, 'serial', { configurable: true, get() { return serial; } });
})();
