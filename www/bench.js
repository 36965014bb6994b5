// Runs the core's benchmark suite in wasm once the page has painted (src/web/bench.rs).
import init, { runBenchmarks } from './pkg/sonarmap.js';

await init();
const out = document.getElementById('out');
requestAnimationFrame(() => setTimeout(() => runBenchmarks(out), 0));
