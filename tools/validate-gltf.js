#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm gltf-validator, pinned in tools/package.json and
// installed into tools/node_modules by scripts/install-deps.sh) on each file given.
// Prints one line per error (and, with --warnings, per warning), then a summary line per file.
// Exit status: 0 when no file has an error, 1 when one has, 2 when it cannot run at all.
'use strict';
const fs = require('fs');
const path = require('path');

let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('validate-gltf: the gltf-validator package is not installed in ' + path.join(__dirname, 'node_modules') +
                ' (run scripts/install-deps.sh, or npm ci in tools/)');
  process.exit(2);
}

const args = process.argv.slice(2);
const showWarnings = args.includes('--warnings');
const files = args.filter((a) => a !== '--warnings');
if (files.length === 0) {
  console.error('usage: validate-gltf.js [--warnings] FILE.gltf|FILE.glb ...');
  process.exit(2);
}

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // every issue
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) => {
          if (err) reject(err.toString());
          else resolve(new Uint8Array(data));
        });
      }),
  });
  const issues = report.issues;
  for (const m of issues.messages) {
    // Severity 0 = error, 1 = warning, 2 = information, 3 = hint.
    if (m.severity === 0 || (showWarnings && m.severity === 1))
      console.log(`${file}: ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer || '/'}: ${m.message}`);
  }
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ${issues.numInfos} infos, ` +
              `${issues.numHints} hints (glTF-Validator ${report.validatorVersion})`);
  return issues.numErrors;
}

(async () => {
  let failed = false;
  for (const file of files) {
    try {
      if ((await validate(file)) > 0) failed = true;
    } catch (e) {
      console.log(`${file}: cannot be validated: ${e}`);
      failed = true;
    }
  }
  process.exit(failed ? 1 : 0);
})();
