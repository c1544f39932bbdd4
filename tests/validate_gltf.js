#!/usr/bin/env node
// Runs the Khronos glTF validator (npm gltf-validator, installed by scripts/install_validator.sh into
// build/npm) on one .gltf or .glb file, loading its external buffers and images relative to the file's
// folder, and prints a summary of the report as JSON on stdout:
//   {"validatorVersion", "file", "numErrors", "numWarnings", "numInfos", "numHints",
//    "issues": [{"code", "severity", "pointer", "message"}, ...]}   (severity 0 error ... 3 hint)
// Exit code: 0 without errors, 1 with errors, 2 when the file could not be validated at all.
// Usage: node tests/validate_gltf.js FILE
// The validator is looked up in $GLTF_VALIDATOR (its package folder), else build/npm next to tests/.
'use strict';
const fs = require('fs');
const path = require('path');

const file = process.argv[2];
if (!file) {
  console.error('usage: validate_gltf.js FILE');
  process.exit(2);
}
const moduleDir = process.env.GLTF_VALIDATOR ||
    path.join(__dirname, '..', 'build', 'npm', 'node_modules', 'gltf-validator');
let validator;
try {
  validator = require(moduleDir);
} catch (e) {
  console.error(`validate_gltf: cannot load the validator from ${moduleDir} (run scripts/install_validator.sh): ${e.message}`);
  process.exit(2);
}

const full = path.resolve(file);
const dir = path.dirname(full);
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(full));
} catch (e) {
  console.error(`validate_gltf: ${e.message}`);
  process.exit(2);
}

validator.validateBytes(bytes, {
  uri: path.basename(full),
  maxIssues: 0,            // report every issue
  writeTimestamp: false,
  // URIs in a glTF are percent-encoded relative references (RFC 3986), resolved against the file's folder.
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    fs.readFile(path.resolve(dir, decodeURIComponent(uri)), (err, data) => {
      if (err) reject(err.toString());
      else resolve(new Uint8Array(data));
    });
  }),
}).then((report) => {
  const issues = report.issues || {};
  const summary = {
    validatorVersion: validator.version(),
    file: full,
    numErrors: issues.numErrors || 0,
    numWarnings: issues.numWarnings || 0,
    numInfos: issues.numInfos || 0,
    numHints: issues.numHints || 0,
    issues: (issues.messages || []).map((m) => ({code: m.code, severity: m.severity, pointer: m.pointer, message: m.message})),
  };
  console.log(JSON.stringify(summary, null, 1));
  process.exit(summary.numErrors > 0 ? 1 : 0);
}, (error) => {
  console.error(`validate_gltf: the validator could not read ${full}: ${error}`);
  process.exit(2);
});
