// Runs the core's benchmark suite in wasm once the page has painted (src/web/bench.rs). The suite
// has its own module (build_web's `bench` build in pkg/bench/), so the map page's leaves it out.
import init, { runBenchmarks } from './pkg/bench/sonarmap.js';

await init();
const out = document.getElementById('out');
requestAnimationFrame(() => setTimeout(() => runBenchmarks(out), 0));
