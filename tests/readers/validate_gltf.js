// Runs the Khronos glTF validator on each file named on the command line and prints its errors
// and warnings (infos and hints are counted only). Exit status: 0 when no file has an error,
// 1 otherwise, 77 when the gltf-validator module cannot be loaded (NODE_PATH names where
// `run.sh test` installed it).
//   node validate_gltf.js FILE.glb FILE.gltf ...
'use strict';
const fs = require('fs');
const path = require('path');

let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.log('SKIP: the gltf-validator module is not installed (NODE_PATH=' +
              (process.env.NODE_PATH || '') + '); `bash packaging/run.sh test` installs it');
  process.exit(77);
}

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,  // no limit
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
        err ? reject(err.toString()) : resolve(new Uint8Array(data)));
    }),
  });
  const issues = report.issues;
  const info = report.info || {};
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints (${info.version ? 'glTF ' +
              info.version : 'no asset version'}, generator ${info.generator || '-'}, ` +
              `${info.totalVertexCount ?? '?'} vertices)`);
  for (const m of issues.messages) {
    if (m.severity > 1) continue;  // 0 error, 1 warning, 2 info, 3 hint
    console.log(`  ${m.severity === 0 ? 'ERROR' : 'warning'} ${m.code} at ${m.pointer || '-'}: ` +
                m.message);
  }
  return issues.numErrors;
}

(async () => {
  let failed = 0;
  for (const file of process.argv.slice(2)) {
    try {
      if (await validate(file) > 0) failed++;
    } catch (e) {
      console.log(`${file}: the validator failed: ${e}`);
      failed++;
    }
  }
  console.log(`${process.argv.length - 2} files validated, ${failed} with errors`);
  process.exit(failed ? 1 : 0);
})();
