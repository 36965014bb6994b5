// Reads a large file off the page's thread with the same wasm core, built with the reader
// (feature `worker`: its own module, which the page at load does not download;
// crates/web/src/loading.rs):
// posts each slice's decoded records and its finished sweeps' clusters as transferred buffers,
// and waits when the page lags.
import init, { readInWorker } from './pkg/worker/sonarmap.js';

const AHEAD = 4; // batches in flight before the reader waits for the page
let sent = 0;
let acked = 0;
let wake = null;

self.onmessage = async ({ data }) => {
  if (data.ack !== undefined) {
    acked = data.ack;
    if (wake) wake();
    return;
  }
  try {
    if (data.floor) {
      // The benchmark module's decoder alone on the same file: the load's floor (bench.rs).
      const bench = await import('./pkg/bench/sonarmap.js');
      await bench.default();
      self.postMessage({ floor: await bench.decodeFloor(data.file, data.config) });
      return;
    }
    const wasm = await init();
    await readInWorker(data.file, data.config, data.params, async (batch, clusters) => {
      self.postMessage({ batch, clusters }, [batch.buffer, clusters.buffer]);
      sent += 1;
      while (sent - acked > AHEAD) await new Promise((resolve) => { wake = resolve; });
    });
    self.postMessage({ end: true, memory: wasm.memory.buffer.byteLength });
  } catch (e) {
    self.postMessage({ error: String(e && e.message ? e.message : e) });
  }
};
