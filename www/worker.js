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

// A module loaded and instantiated: `{ m, wasm }`. Its failure is reported when it is used.
const load = (url) => {
  const loaded = import(url).then(async (m) => ({ m, wasm: await m.default() }));
  loaded.catch(() => {});
  return loaded;
};
// Started as the page's spare reader (name `reader`, crates/web/src/loading.rs `prewarm`),
// before any file is chosen: its clusterer and both modules load now, so a file chosen later
// starts decoding at once (they took 0.1-0.2 s of the 100 MB load on the 2-core machine).
let stopped = null; // why the clusterer stopped, if it did (before a file, nobody heard it)
const start = () => {
  const w = new Worker(new URL(import.meta.url), { type: 'module', name: 'clusterer' });
  w.onerror = (e) => self.postMessage({ error: stopped = e.message || 'the clusterer stopped' });
  w.onmessage = ({ data: failed }) => self.postMessage(failed); // its errors only
  return w;
};
let clusterer = self.name === 'reader' ? start() : null;
let reader = self.name === 'reader' ? load('./pkg/worker/sonarmap.js') : null;
let ahead = self.name === 'clusterer' ? load('./pkg/ahead/sonarmap.js') : null;

function cluster(data) {
  if (data.params !== undefined) {
    const { lane } = data;
    ready = (ahead || load('./pkg/ahead/sonarmap.js')).then(({ m, wasm }) => ({ wasm, sweeps: new m.Ahead(data.params), lane }));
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
    clusterer ||= start();
    if (stopped) throw new Error(stopped);
    clusterer.postMessage({ cluster: true, params: data.params, lane: data.lane }, [data.lane]);
    const { m, wasm } = await (reader || load('./pkg/worker/sonarmap.js'));
    await m.readInWorker(data.file, data.config, async (batch, last) => {
      const memory = last ? wasm.memory.buffer.byteLength : 0;
      clusterer.postMessage({ cluster: true, batch, last, memory }, [batch.buffer]);
      sent += 1;
      while (sent - acked > AHEAD) await new Promise((resolve) => { wake = resolve; });
    });
  } catch (e) {
    self.postMessage({ error: String(e && e.message ? e.message : e) });
  }
};
