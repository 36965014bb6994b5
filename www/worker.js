// Reads a large file off the page's thread (crates/web/src/loading.rs, feature `worker`), in
// two workers that use both cores: this one decodes and hands each batch to its own clusterer
// (this script again, with the module built for speed: pkg/ahead), which makes the sweeps the
// batch finished and hands both back to pass on to the page. Buffers are transferred; the
// reader waits when the page lags. Terminating this worker (Cancel) ends the clusterer too.

const AHEAD = 4; // batches in flight before the reader waits
let sent = 0;
let acked = 0;
let wake = null;
let ready = null; // the clusterer's module and sweeps; batches wait for it, in order
// A turn of the event loop (a message to itself: no timer's clamping), so that the clusterer's
// sweeps are passed on to the page after each batch, not only when the reader must wait.
const turns = new MessageChannel();
const turn = () => new Promise((resolve) => { turns.port1.onmessage = resolve; turns.port2.postMessage(0); });

function cluster(data) {
  if (data.params !== undefined) {
    ready = import('./pkg/ahead/sonarmap.js').then(async (m) => ({ wasm: await m.default(), sweeps: new m.Ahead(data.params) }));
    return ready;
  }
  return ready.then(({ sweeps, wasm }) => {
    const clusters = sweeps.absorb(data.batch, data.last);
    const memory = data.last ? wasm.memory.buffer.byteLength : 0;
    self.postMessage({ batch: data.batch, clusters, last: data.last, memory }, [data.batch.buffer, clusters.buffer]);
  });
}

self.onmessage = async ({ data }) => {
  if (data.ack !== undefined) {
    acked = data.ack;
    if (wake) wake();
    return;
  }
  try {
    if (data.cluster) {
      await cluster(data);
      return;
    }
    if (data.floor) {
      // The benchmark module's decoder alone on the same file: the load's floor (bench.rs).
      const bench = await import('./pkg/bench/sonarmap.js');
      await bench.default();
      self.postMessage({ floor: await bench.decodeFloor(data.file, data.config) });
      return;
    }
    const clusterer = new Worker(new URL(import.meta.url), { type: 'module' });
    clusterer.onerror = (e) => self.postMessage({ error: e.message || 'the clusterer stopped' });
    const { default: init, readInWorker } = await import('./pkg/worker/sonarmap.js');
    const wasm = await init();
    clusterer.onmessage = ({ data: done }) => {
      if (done.error !== undefined) return self.postMessage(done);
      self.postMessage({ batch: done.batch, clusters: done.clusters }, [done.batch.buffer, done.clusters.buffer]);
      if (done.last) self.postMessage({ end: true, memory: wasm.memory.buffer.byteLength + done.memory });
    };
    clusterer.postMessage({ cluster: true, params: data.params });
    await readInWorker(data.file, data.config, async (batch, last) => {
      clusterer.postMessage({ cluster: true, batch, last }, [batch.buffer]);
      sent += 1;
      await turn();
      while (sent - acked > AHEAD) await new Promise((resolve) => { wake = resolve; });
    });
  } catch (e) {
    self.postMessage({ error: String(e && e.message ? e.message : e) });
  }
};
