// Loads the wasm module and hands the page to it. All logic lives in Rust (src/web, src/session).
import init, { App } from './pkg/sonarmap.js';

const fail = (message) => {
  const el = document.getElementById('error');
  el.textContent = message;
  el.hidden = false;
};

try {
  await init();
  // Kept on window so the page's tests and curious users can drive it from the console.
  window.sonarmap = App.mount(document.getElementById('sonarmap'));
  document.documentElement.dataset.ready = 'true';
} catch (e) {
  fail(`sonarmap could not start: ${e && e.message ? e.message : e}. ` +
    'It needs a browser with WebAssembly (any current Chrome, Edge, Firefox or Safari).');
}
