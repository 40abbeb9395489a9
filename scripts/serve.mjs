// A tiny dependency-free static file server for www/ on 127.0.0.1.
//
//   node scripts/serve.mjs            serves www/ on $PORT or 8080 (next free port if busy)
//   import { startServer } from ...   the same, for tests (port 0 = any free port)
//
// Serves only files under the root (no directory listing, no path escapes),
// with the MIME types browsers insist on: application/wasm for streaming
// compilation and text/javascript for module workers.

import { createServer } from 'node:http';
import { createReadStream } from 'node:fs';
import { stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.ico': 'image/x-icon',
  '.ts': 'text/plain; charset=utf-8',
  '.obj': 'text/plain; charset=utf-8',
  '.off': 'text/plain; charset=utf-8',
  '.ply': 'application/octet-stream',
  '.stl': 'application/octet-stream',
  '.md': 'text/plain; charset=utf-8',
};

const DEFAULT_ROOT = fileURLToPath(new URL('../www/', import.meta.url));

/** Resolves a URL path to a file under root, or null if it escapes root. */
function resolvePath(root, urlPath) {
  let path;
  try {
    path = decodeURIComponent(urlPath.split('?')[0].split('#')[0]);
  } catch {
    return null;
  }
  if (path.endsWith('/')) path += 'index.html';
  const full = resolve(root, '.' + normalize('/' + path));
  return full === root || full.startsWith(root.endsWith(sep) ? root : root + sep) ? full : null;
}

function handler(root) {
  return async (req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      res.writeHead(405, { Allow: 'GET, HEAD' }).end();
      return;
    }
    const file = resolvePath(root, req.url ?? '/');
    const info = file && (await stat(file).catch(() => null));
    if (!info || !info.isFile()) {
      res.writeHead(404, { 'Content-Type': 'text/plain; charset=utf-8' }).end('not found\n');
      return;
    }
    res.writeHead(200, {
      'Content-Type': MIME[extname(file).toLowerCase()] ?? 'application/octet-stream',
      'Content-Length': info.size,
      // A development server: always serve the freshly built module.
      'Cache-Control': 'no-store',
      'X-Content-Type-Options': 'nosniff',
    });
    if (req.method === 'HEAD') res.end();
    else createReadStream(file).pipe(res);
  };
}

/**
 * Starts serving `root` on 127.0.0.1. With `fallback`, a busy port moves on
 * to the next one (up to 20 tries). Resolves to { server, url }.
 */
export function startServer({ root = DEFAULT_ROOT, port = 0, fallback = false } = {}) {
  const absRoot = resolve(root);
  return new Promise((resolvePromise, reject) => {
    const tryPort = (p, triesLeft) => {
      const server = createServer(handler(absRoot));
      server.once('error', (err) => {
        if (err.code === 'EADDRINUSE' && fallback && triesLeft > 0) tryPort(p + 1, triesLeft - 1);
        else reject(err);
      });
      server.listen(p, '127.0.0.1', () => {
        const { port: actual } = server.address();
        resolvePromise({ server, url: `http://127.0.0.1:${actual}/` });
      });
    };
    tryPort(port, 20);
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const port = process.env.PORT ? Number(process.env.PORT) : 8080;
  if (!Number.isInteger(port) || port < 0 || port > 65535) {
    console.error(`PORT must be a port number, got ${process.env.PORT}`);
    process.exit(2);
  }
  const { url } = await startServer({ port, fallback: true });
  console.log(`ricciquad page: ${url}  (Ctrl+C to stop)`);
}
