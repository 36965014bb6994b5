// Loads the wasm module and hands the page to it. All logic lives in Rust (crates/web, crates/state).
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
  offline();
} catch (e) {
  fail(`sonarmap could not start: ${e && e.message ? e.message : e}. ` +
    'It needs a browser with WebAssembly (any current Chrome, Edge, Firefox or Safari).');
}

// The service worker (www/sw.js) keeps the page's files for offline use and installing.
// `?sw=off` opts out and removes it (for debugging a server; the tests use fresh profiles).
function offline() {
  if (!('serviceWorker' in navigator)) return;
  const off = new URLSearchParams(location.search).get('sw') === 'off';
  if (off) {
    navigator.serviceWorker.getRegistrations().then((all) => all.forEach((r) => r.unregister()), () => {});
    return;
  }
  navigator.serviceWorker.register('sw.js', { updateViaCache: 'none' }).catch((e) => {
    console.warn(`sonarmap: no offline copy (${e && e.message ? e.message : e})`);
  });
}
