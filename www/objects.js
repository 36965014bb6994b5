// The page's objects worker (crates/web/src/tracker.rs starts it): the object memory across
// sweeps (crates/state/src/tracker.rs), off the page's thread and out of its module at load,
// in the large-file worker's module (feature `objects`). The page posts each message as a
// Float64Array and gets back the objects after a sweep (a Float64Array) or an export's text.
// It also reads scenes' JSON for the page (a string: the scene as numbers, `{ scene }`, or why
// not, `{ sceneError }`), so the page's module carries no scene parser.
const ready = import('./pkg/worker/sonarmap.js').then(async (m) => {
  await m.default();
  return { m, objects: new m.Objects() };
});

const text = (e) => String(e && e.message ? e.message : e);

self.onmessage = async ({ data }) => {
  const scene = typeof data === 'string';
  try {
    // Every message waits for the same promise: they are taken in the order they came.
    const { m, objects } = await ready;
    if (scene) {
      const numbers = m.sceneNumbers(data);
      self.postMessage({ scene: numbers }, [numbers.buffer]);
      return;
    }
    const answer = objects.handle(data);
    if (answer instanceof Float64Array) self.postMessage(answer, [answer.buffer]);
    else if (answer !== undefined) self.postMessage(answer);
  } catch (e) {
    self.postMessage(scene ? { sceneError: text(e) } : { error: text(e) });
  }
};
