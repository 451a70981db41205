// Validates one .glb/.gltf with the Khronos glTF-Validator.
//   node validate.mjs FILE
// Prints every message (severity code pointer: text) and a summary line; exits 0 only when the
// report has 0 errors and 0 warnings (infos and hints are listed but allowed), 1 otherwise,
// 2 when the file cannot be read or validated at all.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const kSeverity = ['error', 'warning', 'info', 'hint'];

async function main() {
  const file = process.argv[2];
  if (!file) {
    console.error('usage: node validate.mjs FILE');
    return 2;
  }
  const data = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(data, {
    uri: path.basename(file),
    maxIssues: 0,  // no limit
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)))
          .then((bytes) => new Uint8Array(bytes)),
  });
  const issues = report.issues;
  for (const m of issues.messages) {
    console.log(`${kSeverity[m.severity] ?? m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  }
  console.log(`validate: ${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints`);
  return issues.numErrors === 0 && issues.numWarnings === 0 ? 0 : 1;
}

main().then((code) => process.exit(code), (err) => {
  console.error(`validate: ${err && err.message ? err.message : err}`);
  process.exit(2);
});
