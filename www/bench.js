// Runs the core's benchmark suite in wasm once the page has painted (src/web/bench.rs).
import init, { runBenchmarks } from './pkg/sonarmap.js';

await init();
const out = document.getElementById('out');
// `bench.html?render`: only the render cases.
const renderOnly = new URLSearchParams(location.search).has('render');
requestAnimationFrame(() => setTimeout(() => runBenchmarks(out, renderOnly), 0));
