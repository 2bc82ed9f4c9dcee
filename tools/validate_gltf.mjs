#!/usr/bin/env node
// Validate glTF/GLB files with the Khronos glTF validator; fail on any error
// or warning (infos and hints are printed, not counted).
//   node tools/validate_gltf.mjs FILE...
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const files = process.argv.slice(2);
if (!files.length) {
  console.error('usage: validate_gltf.mjs FILE...');
  process.exit(2);
}
let failed = 0;
for (const file of files) {
  const dir = path.dirname(file);
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 200,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(dir, decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints`);
  for (const m of messages) {
    const sev = ['error', 'warning', 'info', 'hint'][m.severity];
    console.log(`  ${sev} ${m.code} ${m.pointer || ''}: ${m.message}`);
  }
  if (numErrors || numWarnings) failed++;
}
process.exit(failed ? 1 : 0);
