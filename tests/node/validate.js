// The Khronos glTF-Validator as a line server: one JSON request per line on standard input,
// {"name": ..., "format": "glb" | "gltf", "data": base64}, one JSON line of the report's
// issues back on standard output. Started once per test session (tests/node_tools.py).
"use strict";
const readline = require("readline");
const validator = require(process.argv[2]);

const lines = readline.createInterface({ input: process.stdin });
let queue = Promise.resolve();
lines.on("line", (line) => {
  queue = queue.then(async () => {
    const request = JSON.parse(line);
    const data = new Uint8Array(Buffer.from(request.data, "base64"));
    try {
      const report = await validator.validateBytes(data, {
        uri: request.name,
        format: request.format,
        maxIssues: 0,
        externalResourceFunction: () => Promise.reject(new Error("no external resources")),
      });
      process.stdout.write(JSON.stringify({ issues: report.issues }) + "\n");
    } catch (error) {
      process.stdout.write(JSON.stringify({ failure: String(error) }) + "\n");
    }
  });
});
