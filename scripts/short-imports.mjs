// Gives the wasm module's imports short names, in the module and in its JS glue together.
//
// Why: wasm-bindgen names each import after its JS function plus a 16-digit hash
// (`__wbg_setattribute_0123456789abcdef`), some 200 of them, and the names are written twice,
// in the module's import section and as the keys of the glue's import object. The hashes do not
// compress: about 3 kB of the gzipped page. Here each becomes a name of a few letters.
//
// Safe by construction: a name is only changed where the glue holds it exactly once, as an
// object key (`name:` after `{` or `,`); if any name is not found so, nothing is written and the
// build keeps wasm-bindgen's names (the script says so). The module's other sections are copied
// byte for byte.
//
// Usage: node scripts/short-imports.mjs pkg/sonarmap_bg.wasm pkg/sonarmap.js
import { readFileSync, writeFileSync } from 'node:fs';

const [wasmPath, jsPath] = process.argv.slice(2);
if (!wasmPath || !jsPath) {
  console.error('usage: short-imports.mjs MODULE.wasm GLUE.js');
  process.exit(2);
}
const wasm = readFileSync(wasmPath);
let js = readFileSync(jsPath, 'utf8');

/** An unsigned LEB128 at `at`: [value, the offset after it]. */
function uleb(buf, at) {
  let value = 0;
  let shift = 0;
  for (;;) {
    const byte = buf[at++];
    value += (byte & 0x7f) * 2 ** shift;
    shift += 7;
    if (byte < 0x80) return [value, at];
  }
}

/** `n` as an unsigned LEB128. */
function leb(n) {
  const out = [];
  do {
    let byte = n % 128;
    n = Math.floor(n / 128);
    if (n > 0) byte |= 0x80;
    out.push(byte);
  } while (n > 0);
  return Buffer.from(out);
}

const name = (s) => Buffer.concat([leb(Buffer.byteLength(s)), Buffer.from(s)]);

/** The `i`th short name: a letter, then letters and digits (never a JS keyword: all have a `$`). */
function short(i) {
  const first = 'abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ';
  let s = first[i % first.length];
  for (i = Math.floor(i / first.length); i > 0; i = Math.floor(i / first.length)) s += first[i % first.length];
  return `${s}$`;
}

/** Where `key` is an object key in the glue: the indexes of `{key:` / `,key:` (either quoted or bare). */
function keyAt(key) {
  const found = [];
  for (const form of [key, JSON.stringify(key)]) {
    let at = js.indexOf(form);
    while (at !== -1) {
      const before = js[at - 1];
      const after = js[at + form.length];
      if ((before === '{' || before === ',') && after === ':') found.push([at, form.length]);
      at = js.indexOf(form, at + 1);
    }
  }
  return found;
}

const occurrences = (s) => js.split(s).length - 1;

// Find the import section (id 2).
let at = 8;
let section = null;
while (at < wasm.length) {
  const id = wasm[at];
  const [size, body] = uleb(wasm, at + 1);
  if (id === 2) section = { start: at, body, end: body + size };
  at = body + size;
}
if (!section) process.exit(0);

const [count, first] = uleb(wasm, section.body);
const entries = [];
at = first;
for (let i = 0; i < count; i++) {
  const [ml, m0] = uleb(wasm, at);
  const module = wasm.toString('utf8', m0, m0 + ml);
  const [fl, f0] = uleb(wasm, m0 + ml);
  const field = wasm.toString('utf8', f0, f0 + fl);
  const descStart = f0 + fl;
  // The import's description: a kind byte, then its type (function: an index; table: a
  // reference type and limits; memory: limits; global: a value type and mutability).
  const kind = wasm[descStart];
  let end = descStart + 1;
  const limits = (p) => {
    const [flags, q] = uleb(wasm, p);
    let r = uleb(wasm, q)[1];
    if (flags & 1) r = uleb(wasm, r)[1];
    return r;
  };
  if (kind === 0) end = uleb(wasm, end)[1];
  else if (kind === 1) end = limits(end + 1);
  else if (kind === 2) end = limits(end);
  else if (kind === 3) end += 2;
  else {
    console.error(`short-imports: an import of kind ${kind}: names left as they are`);
    process.exit(0);
  }
  entries.push({ module, field, desc: wasm.subarray(descStart, end) });
  at = end;
}

// The new names, and the glue's edits (each checked to be the one place the name is a key).
const edits = [];
const renamed = new Map();
let next = 0;
for (const e of entries) {
  if (renamed.has(`${e.module}\0${e.field}`)) continue;
  const spots = keyAt(e.field);
  if (spots.length !== 1 || occurrences(e.field) !== 1) {
    console.error(`short-imports: \`${e.field}\` is not once a key of the glue: names left as they are`);
    process.exit(0);
  }
  // A name the glue does not already hold anywhere (so no edit can make a second key).
  let to = short(next++);
  while (occurrences(to) !== 0) to = short(next++);
  renamed.set(`${e.module}\0${e.field}`, to);
  edits.push({ at: spots[0][0], length: spots[0][1], to });
}
edits.sort((a, b) => b.at - a.at);
for (const { at: i, length, to } of edits) js = js.slice(0, i) + to + js.slice(i + length);

const body = Buffer.concat([
  leb(count),
  ...entries.map((e) => Buffer.concat([name(e.module), name(renamed.get(`${e.module}\0${e.field}`)), e.desc])),
]);
const out = Buffer.concat([
  wasm.subarray(0, section.start),
  Buffer.from([2]),
  leb(body.length),
  body,
  wasm.subarray(section.end),
]);
writeFileSync(wasmPath, out);
writeFileSync(jsPath, js);
console.error(`short-imports: ${renamed.size} imports renamed (${wasm.length - out.length} bytes less in the module)`);
