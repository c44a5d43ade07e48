// Runs the Khronos glTF validator on one .glb: prints its counts and messages, exits 1 when it
// reports an error (or cannot read the file), 0 otherwise.
// usage: node validate_gltf.mjs VIEWER_DIR FILE.glb
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import path from 'node:path';

const [viewerDir, file] = process.argv.slice(2);
const require = createRequire(path.join(path.resolve(viewerDir), 'package.json'));
const validator = require('gltf-validator');

try {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, { uri: path.basename(file), maxIssues: 100 });
  const { numErrors, numWarnings, numInfos, messages } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos`);
  for (const m of messages) console.log(`  ${m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  console.log(`  vertices ${report.info?.totalVertexCount}, triangles ${report.info?.totalTriangleCount}`);
  process.exit(numErrors > 0 ? 1 : 0);
} catch (error) {
  console.error(`${file}: ${error}`);
  process.exit(1);
}
