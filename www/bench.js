// Runs the core's benchmark suite in wasm once the page has painted (crates/web/src/bench.rs). The suite
// has its own module (build_web's `bench` build in pkg/bench/), so the map page's leaves it out.
import init, { runBenchmarks } from './pkg/bench/sonarmap.js';

await init();
const out = document.getElementById('out');
// `bench.html?render`: only the render cases.
const renderOnly = new URLSearchParams(location.search).has('render');
requestAnimationFrame(() => setTimeout(() => runBenchmarks(out, renderOnly), 0));
