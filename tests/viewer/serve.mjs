// A static file server for the viewer test: serves VIEWER_DIR, and MODEL at /model.glb, on
// 127.0.0.1 at a free port, which it prints on its first line.
// usage: node serve.mjs VIEWER_DIR MODEL.glb
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import path from 'node:path';

const [viewerDir, model] = process.argv.slice(2);
const root = path.resolve(viewerDir);
const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary' };

const server = createServer(async (request, response) => {
  const name = decodeURIComponent(new URL(request.url, 'http://localhost').pathname);
  const file = name === '/model.glb' ? path.resolve(model) : path.join(root, path.normalize(name));
  if (name !== '/model.glb' && !file.startsWith(root + path.sep)) {
    response.writeHead(403).end();
    return;
  }
  try {
    const body = await readFile(file);
    response.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
    response.end(body);
  } catch {
    response.writeHead(404).end();
  }
});
server.listen(0, '127.0.0.1', () => console.log(server.address().port));
