// Validates glTF files with the Khronos glTF-Validator. Prints one JSON object per file:
// {"file", "errors", "warnings", "infos", "messages": [{code, severity, pointer, message}]}.
// Exit status 1 when any file has an error.
// usage: node validate.mjs FILE.glb|FILE.gltf ...
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

let failed = false;
for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        try {
          resolve(new Uint8Array(fs.readFileSync(path.resolve(path.dirname(file), decodeURIComponent(uri)))));
        } catch (e) {
          reject(e.toString());
        }
      }),
  });
  const issues = report.issues;
  const out = {
    file,
    errors: issues.numErrors,
    warnings: issues.numWarnings,
    infos: issues.numInfos,
    messages: issues.messages.map((m) => ({ code: m.code, severity: m.severity, pointer: m.pointer, message: m.message })),
  };
  if (issues.numErrors > 0) failed = true;
  console.log(JSON.stringify(out));
}
process.exit(failed ? 1 : 0);
