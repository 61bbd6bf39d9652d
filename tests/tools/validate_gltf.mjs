// Usage: node validate_gltf.mjs FILE
// Prints the Khronos glTF-Validator report for FILE as JSON on stdout and exits 0 (the caller
// reads issues.numErrors). External resources are read relative to FILE. Exits 2 when the file
// cannot be read or the validator throws, printing the reason on stderr.
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import path from 'node:path';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate_gltf.mjs FILE');
  process.exit(2);
}
try {
  const bytes = new Uint8Array(await readFile(file));
  const dir = path.dirname(file);
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 200,
    externalResourceFunction: (uri) =>
      readFile(path.resolve(dir, decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  process.stdout.write(JSON.stringify(report) + '\n');
} catch (e) {
  console.error('validate_gltf.mjs: ' + (e && e.message ? e.message : String(e)));
  process.exit(2);
}
