#!/usr/bin/env node
// Runs the Khronos glTF Validator (npm package gltf-validator, installed into tools/ by
// scripts/setup.sh) on each file given and prints one JSON line per file:
//   {"file": ..., "errors": N, "warnings": N, "infos": N, "hints": N, "messages": [first 20 issues]}
// Exit code: 0 if no file has errors, 1 if one has, 2 on a usage or I/O problem.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require(path.join(__dirname, 'node_modules', 'gltf-validator'));

async function main(files) {
  if (files.length === 0) {
    console.error('usage: validate_gltf.js FILE.glb|FILE.gltf...');
    return 2;
  }
  let worst = 0;
  for (const file of files) {
    let bytes;
    try {
      bytes = new Uint8Array(fs.readFileSync(file));
    } catch (e) {
      console.error(`${file}: ${e.message}`);
      return 2;
    }
    const report = await validator.validateBytes(bytes, {uri: path.basename(file), maxIssues: 1000});
    const issues = report.issues;
    console.log(JSON.stringify({
      file,
      errors: issues.numErrors,
      warnings: issues.numWarnings,
      infos: issues.numInfos,
      hints: issues.numHints,
      messages: issues.messages.slice(0, 20).map((m) => `${m.code} ${m.pointer || ''}: ${m.message}`),
    }));
    if (issues.numErrors > 0) worst = 1;
  }
  return worst;
}

main(process.argv.slice(2)).then((code) => process.exit(code), (e) => {
  console.error(e && e.message ? e.message : String(e));
  process.exit(2);
});
