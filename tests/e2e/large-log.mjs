// The 100 MB log of large.test.mjs and scripts/large-ab.mjs: two sweeps (up and down, 1° steps)
// with two walls and no-echo gaps, then one bad line, repeated to 100 MB. Every number is known:
// 2 sweeps and 1 bad line per block.
import { writeFileSync } from 'node:fs';

/** Writes the log to `file`; returns how many blocks it holds. */
export function writeLargeLog(file) {
  let block = '';
  for (const dir of [1, -1]) {
    for (let k = 0; k <= 180; k += 1) {
      const a = dir > 0 ? k : 180 - k;
      const r = a < 40 ? 120 + (a % 3) : a > 100 && a < 140 ? 60 + (a % 2) : 0;
      block += `${a},${r}\n`;
    }
  }
  block += 'not a reading\n';
  const blocks = Math.ceil(100e6 / block.length);
  writeFileSync(file, block.repeat(blocks));
  return blocks;
}
