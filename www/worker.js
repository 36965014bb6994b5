// Reads a large file off the page's thread (crates/web/src/loading.rs, feature `worker`), in
// two workers that use both cores: this one decodes and hands each batch to its own clusterer
// (this script again, with the module built for speed: pkg/ahead), which makes the sweeps the
// batch finished and posts both straight to the page on the channel the page gave (`lane`).
// Buffers are transferred; the reader waits when the page lags (it acks each batch to the
// reader). Terminating this worker (Cancel) ends the clusterer too. Started with `poses` (the
// page's "Estimate poses", crates/web/src/stops.rs), it is the pose search instead: the same
// module opens the log's bytes again (a large file's from its handle), places its stops and
// answers their numbers and words.
const AHEAD = 4; // batches in flight before the reader waits
let sent = 0;
let acked = 0;
let wake = null;
let ready = null; // the clusterer's module, sweeps and lane to the page; batches wait for it, in order

function cluster(data) {
  if (data.params !== undefined) {
    const { lane } = data;
    ready = import('./pkg/ahead/sonarmap.js').then(async (m) => ({ wasm: await m.default(), sweeps: new m.Ahead(data.params), lane }));
    return ready;
  }
  return ready.then(({ sweeps, wasm, lane }) => {
    const clusters = sweeps.absorb(data.batch, data.last);
    lane.postMessage({ batch: data.batch, clusters }, [data.batch.buffer, clusters.buffer]);
    if (data.last) lane.postMessage({ end: true, memory: data.memory + wasm.memory.buffer.byteLength });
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
    if (data.poses) {
      const { default: init, estimatePoses } = await import('./pkg/worker/sonarmap.js');
      await init().catch((e) => { throw new Error(`Estimate poses failed: its module did not load (${e.message}); reload the page`); });
      const bytes = data.poses instanceof Blob ? new Uint8Array(await data.poses.arrayBuffer()) : data.poses;
      const { numbers, words } = estimatePoses(bytes, data.name, data.decoder, data.params, data.spans);
      self.postMessage({ numbers, words }, [numbers.buffer]);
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
    clusterer.onmessage = ({ data: failed }) => self.postMessage(failed); // its errors only
    clusterer.postMessage({ cluster: true, params: data.params, lane: data.lane }, [data.lane]);
    const { default: init, readInWorker } = await import('./pkg/worker/sonarmap.js');
    const wasm = await init();
    await readInWorker(data.file, data.config, async (batch, last) => {
      const memory = last ? wasm.memory.buffer.byteLength : 0;
      clusterer.postMessage({ cluster: true, batch, last, memory }, [batch.buffer]);
      sent += 1;
      while (sent - acked > AHEAD) await new Promise((resolve) => { wake = resolve; });
    });
  } catch (e) {
    self.postMessage({ error: String(e && e.message ? e.message : e) });
  }
};
