// Serves the viewer (this folder) and one model at /model.glb on 127.0.0.1, at PORT or a free
// port, which it prints on its first line; open http://127.0.0.1:PORT/?model=/model.glb.
// usage: node viewer/serve.mjs MODEL.glb [PORT]
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const [model, port = 0] = process.argv.slice(2);
if (!model) {
  console.error('usage: node viewer/serve.mjs MODEL.glb [PORT]');
  process.exit(2);
}
const root = path.dirname(fileURLToPath(import.meta.url));
const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary' };

const server = createServer(async (request, response) => {
  const requested = decodeURIComponent(new URL(request.url, 'http://localhost').pathname);
  const name = requested === '/' ? '/index.html' : requested;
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
server.listen(Number(port), '127.0.0.1', () => console.log(server.address().port));
