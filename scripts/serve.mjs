// A tiny static file server for the page: correct MIME types (application/wasm for streaming
// compilation), no caching (a rebuilt module is never served stale), loopback only.
// Usage: node scripts/serve.mjs DIR [PORT]   — PORT 0 picks a free port.
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { pathToFileURL } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm',
  '.json': 'application/json',
  '.webmanifest': 'application/manifest+json',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.txt': 'text/plain; charset=utf-8',
  '.csv': 'text/csv; charset=utf-8',
};

/**
 * The page's Content-Security-Policy, sent with every file (the pages carry the same in a
 * `<meta>`, for any other server; `frame-ancestors` only works as a header). Only this origin's
 * files; no inline script or style and no eval; `'wasm-unsafe-eval'` lets WebAssembly compile.
 */
export const CSP = [
  "default-src 'self'", "script-src 'self' 'wasm-unsafe-eval'", "style-src 'self'", "img-src 'self'",
  "connect-src 'self'", "worker-src 'self'", "manifest-src 'self'", "font-src 'self'", "object-src 'none'",
  "base-uri 'none'", "form-action 'none'", "frame-ancestors 'none'",
].join('; ');

/**
 * Serves `dir` on 127.0.0.1:`port`; resolves to { url, close }. `onRequest(path, req)`, if given,
 * is told of every request before it is answered (the e2e size figure counts what a load fetches).
 */
export function serve(dir, port = 0, { onRequest } = {}) {
  const root = resolve(dir);
  const server = createServer(async (req, res) => {
    try {
      const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      onRequest?.(path, req);
      let file = normalize(join(root, path));
      if (file !== root && !file.startsWith(root + sep)) throw Object.assign(new Error('outside'), { code: 'ENOENT' });
      if ((await stat(file)).isDirectory()) file = join(file, 'index.html');
      const body = await readFile(file);
      res.writeHead(200, {
        'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream',
        'Cache-Control': 'no-cache',
        'X-Content-Type-Options': 'nosniff',
        'Content-Security-Policy': CSP,
        'Referrer-Policy': 'no-referrer',
        'Cross-Origin-Opener-Policy': 'same-origin',
      });
      res.end(body);
    } catch (e) {
      res.writeHead(e.code === 'ENOENT' || e.code === 'ENOTDIR' ? 404 : 500, { 'Content-Type': 'text/plain' });
      res.end(e.code === 'ENOENT' || e.code === 'ENOTDIR' ? 'not found\n' : 'server error\n');
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, '127.0.0.1', () => {
      const { port: p } = server.address();
      // Closing also drops kept-alive connections, so a test can take the site offline at once.
      const close = () => new Promise((done) => { server.close(done); server.closeAllConnections(); });
      ok({ url: `http://127.0.0.1:${p}/`, close });
    });
  });
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const [dir = 'www', port = '8080'] = process.argv.slice(2);
  serve(dir, Number(port)).then(
    ({ url }) => console.log(`sonarmap: serving ${resolve(dir)} at ${url}`),
    (e) => { console.error(`sonarmap: cannot serve on port ${port}: ${e.message}`); process.exit(1); },
  );
}
