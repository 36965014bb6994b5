// The house rules that neither rustc nor clippy checks (scripts/test runs this; ARCHITECTURE.md
// states them):
//   - no `#[path]` attribute: every source file is compiled into exactly one crate;
//   - no glob that re-exports another of our crates (`pub use sonarmap_core::*`);
//   - web-sys, js-sys and the wasm-bindgen runtime only in the web crate's manifest (the browser
//     stays out of every other layer; wasm-bindgen-test as a dev-dependency is fine);
//   - no source file over 800 lines (inline tests included), no function over 150 (counted from
//     its `fn` line to its closing brace, comments and blank lines included: clippy's
//     too_many_lines, also on, counts only code);
//   - no import cycle between the modules of a crate: two sibling modules never use each other,
//     directly or round a loop (a module may use its parent's items and its children's). A
//     module's inline tests (`#[cfg(test)] mod …` to the end of its file) are not counted: a
//     fast path's test may check it against a sibling's reference implementation.
// Crates cannot import upwards: cargo refuses a dependency cycle, and each crate's manifest names
// only the crates below it.
//
// Usage: node scripts/check-layers.mjs [ROOT]   (exit 1 with a list of what is wrong)
import { readFileSync, readdirSync, statSync } from 'node:fs';
import { join, relative, sep } from 'node:path';

const ROOT = process.argv[2] ?? new URL('..', import.meta.url).pathname;
const MAX_LINES = 800;
const MAX_FN_LINES = 150;

/** Functions longer than MAX_FN_LINES in a file's lines, as [name, first line, length]. */
function longFunctions(lines) {
  const out = [];
  const strip = (l) => l.replace(/"(\\.|[^"\\])*"/g, '""').replace(/'(\\.|[^'\\])'/g, "''").split('//')[0];
  lines.forEach((line, i) => {
    const m = line.match(/^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)/);
    if (!m) return;
    let depth = 0;
    let started = false;
    for (let j = i; j < lines.length; j++) {
      const code = strip(lines[j]);
      for (const ch of code) {
        if (ch === '{') { depth++; started = true; } else if (ch === '}') depth--;
      }
      if (!started && code.trimEnd().endsWith(';')) return; // a declaration without a body
      if (started && depth <= 0) {
        if (j - i + 1 > MAX_FN_LINES) out.push([m[6], i + 1, j - i + 1]);
        return;
      }
    }
  });
  return out;
}
const SKIP = new Set(['target', 'node_modules', '.git', 'pkg', 'artifacts', 'corpus', 'baseline']);
const problems = [];

/** Every file under `dir` whose name ends with `ext`, skipping build output. */
function filesUnder(dir, ext, out = []) {
  for (const name of readdirSync(dir)) {
    if (SKIP.has(name)) continue;
    const path = join(dir, name);
    if (statSync(path).isDirectory()) filesUnder(path, ext, out);
    else if (name.endsWith(ext)) out.push(path);
  }
  return out;
}

const rel = (p) => relative(ROOT, p).split(sep).join('/');

// Files: #[path], globs, length.
const rustFiles = filesUnder(ROOT, '.rs');
for (const file of rustFiles) {
  const text = readFileSync(file, 'utf8');
  const lines = text.split('\n');
  lines.forEach((line, i) => {
    if (/#\[\s*path\s*=/.test(line)) problems.push(`${rel(file)}:${i + 1}: a #[path] attribute (compile each file in one crate)`);
    if (/pub\s+use\s+sonarmap_\w+::\*/.test(line)) problems.push(`${rel(file)}:${i + 1}: a glob re-export of another crate`);
  });
  const count = text.endsWith('\n') ? lines.length - 1 : lines.length;
  if (count > MAX_LINES) problems.push(`${rel(file)}: ${count} lines (at most ${MAX_LINES}: split it by concept)`);
  for (const [name, at, length] of longFunctions(lines)) {
    problems.push(`${rel(file)}:${at}: fn ${name} is ${length} lines (at most ${MAX_FN_LINES}: give its parts names)`);
  }
}

// Manifests: the browser's crates only in the web crate.
const BROWSER_CRATES = ['web-sys', 'js-sys', 'wasm-bindgen', 'wasm-bindgen-futures', 'serde-wasm-bindgen'];
for (const file of filesUnder(ROOT, 'Cargo.toml')) {
  if (rel(file) === 'crates/web/Cargo.toml') continue;
  let section = '';
  readFileSync(file, 'utf8').split('\n').forEach((line, i) => {
    const header = line.match(/^\s*\[([^\]]+)\]/);
    if (header) section = header[1];
    if (!/dependencies/.test(section)) return;
    const dep = line.match(/^\s*([A-Za-z0-9_-]+)\s*[=.]/)?.[1];
    if (dep && BROWSER_CRATES.includes(dep) && !/dev-dependencies/.test(section)) {
      problems.push(`${rel(file)}:${i + 1}: ${dep} outside the web crate (crates/web)`);
    }
  });
}

// Module cycles, crate by crate. A file's module path: src/lib.rs or src/main.rs is the crate
// root [], src/a.rs and src/a/mod.rs are [a], src/a/b.rs is [a, b].
function moduleOf(srcDir, file) {
  const parts = relative(srcDir, file).split(sep);
  const last = parts.pop().replace(/\.rs$/, '');
  if (last !== 'mod' && !(parts.length === 0 && (last === 'lib' || last === 'main'))) parts.push(last);
  return parts;
}

/**
 * The absolute module paths a file of module `here` names: `crate::a::b` is [a], `super::c` is
 * the parent's child c, `super::super::d` the grandparent's, `crate::{a, b::c}` is [a] and [b].
 * Only the first segment past the start matters: that is the module the name lives in.
 */
function referencesOf(text, here) {
  const tests = text.search(/^#\[cfg\([^\n]*\btest\b[^\n]*\)\]\s*\n(\s*#\[[^\n]*\]\s*\n)*\s*(pub(\([a-z]+\))?\s+)?mod \w+/m);
  const code = (tests < 0 ? text : text.slice(0, tests)).replace(/\/\/.*$/gm, ''); // comments: doc links are not imports
  const refs = [];
  for (const m of code.matchAll(/\b(crate|super)((?:::super)*)(?:::([a-z_][a-z0-9_]*)|::\{([^}]*)\})/g)) {
    // `super` from module [a, b] (a/b.rs or a/b/mod.rs) is [a]; each further `super` one more up.
    const ups = m[1] === 'crate' ? here.length : 1 + m[2].split('::super').length - 1;
    const start = here.slice(0, Math.max(0, here.length - ups));
    const firsts = m[3] !== undefined ? [m[3]] : m[4].split(',').map((item) => item.trim().split('::')[0].trim());
    for (const first of firsts) {
      if (/^[a-z_][a-z0-9_]*$/.test(first) && first !== 'self' && first !== 'super') refs.push(start.concat([first]));
    }
  }
  return refs;
}

for (const manifest of filesUnder(ROOT, 'Cargo.toml')) {
  const dir = manifest.slice(0, -'Cargo.toml'.length);
  const src = join(dir, 'src');
  let files;
  try {
    files = filesUnder(src, '.rs');
  } catch {
    continue;
  }
  // Edges between siblings: parent path -> Map(from -> Set(to)).
  const edges = new Map();
  for (const file of files) {
    const here = moduleOf(src, file);
    for (const target of referencesOf(readFileSync(file, 'utf8'), here)) {
      let k = 0;
      while (k < here.length && k < target.length && here[k] === target[k]) k++;
      if (k >= here.length || k >= target.length) continue; // an ancestor or a descendant
      const parent = here.slice(0, k).join('::');
      if (!edges.has(parent)) edges.set(parent, new Map());
      const from = edges.get(parent);
      if (!from.has(here[k])) from.set(here[k], new Map());
      if (!from.get(here[k]).has(target[k])) from.get(here[k]).set(target[k], rel(file));
    }
  }
  // A cycle among the siblings of each parent (depth-first search).
  for (const [parent, graph] of edges) {
    const state = new Map();
    const stack = [];
    const visit = (node) => {
      state.set(node, 'open');
      stack.push(node);
      for (const [next, file] of graph.get(node) ?? []) {
        if (state.get(next) === 'open') {
          const loop = stack.slice(stack.indexOf(next)).concat([next]);
          const where = parent ? `${parent}::` : '';
          problems.push(`${rel(src)}: modules ${loop.map((m) => where + m).join(' -> ')} use each other (first seen in ${file})`);
        } else if (!state.has(next)) visit(next);
      }
      stack.pop();
      state.set(node, 'done');
    };
    for (const node of graph.keys()) if (!state.has(node)) visit(node);
  }
}

if (problems.length) {
  console.error(`check-layers: ${problems.length} problem(s):\n  ${problems.join('\n  ')}`);
  process.exit(1);
}
console.log(`check-layers: ${rustFiles.length} Rust files: no #[path], no crate globs, no file over ${MAX_LINES} lines or function over ${MAX_FN_LINES}, no module cycles; the browser only in crates/web`);
