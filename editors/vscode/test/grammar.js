// The grammar's tests: the assertions of test/cases/*.rlgrid (vscode-tmgrammar-test),
// and the scopes of every shipped scenario against the reviewed snapshots in
// test/scenarios/*.rlgrid.snap (vscode-tmgrammar-snap; `node test/grammar.js -u` rewrites
// them). The scenarios are copied from ../../scenarios first, so the snapshots always
// describe the files that ship.
const { execFileSync } = require("child_process");
const fs = require("fs");
const path = require("path");

const here = __dirname;
const shipped = path.join(here, "..", "..", "..", "scenarios");
const copies = path.join(here, "scenarios");
fs.mkdirSync(copies, { recursive: true });
const names = fs.readdirSync(shipped).filter((n) => n.endsWith(".rlgrid")).sort();
if (names.length === 0) {
  throw new Error(`no scenarios under ${shipped}`);
}
for (const name of names) {
  fs.copyFileSync(path.join(shipped, name), path.join(copies, name));
}
for (const snap of fs.readdirSync(copies).filter((n) => n.endsWith(".snap"))) {
  if (!names.includes(snap.replace(/\.snap$/, ""))) {
    throw new Error(`${snap}: its scenario is gone; delete the snapshot`);
  }
}
// The snapshot tool writes a missing snapshot and passes: in CI that would be a snapshot
// nobody reviewed, so a shipped scenario without one fails there.
if (process.env.CI) {
  const missing = names.filter((n) => !fs.existsSync(path.join(copies, `${n}.snap`)));
  if (missing.length > 0) {
    throw new Error(`no reviewed grammar snapshot for ${missing.join(", ")}: run \`node test/grammar.js\` and review it`);
  }
}
const grammar = path.join(here, "..", "syntaxes", "rlgrid.tmLanguage.json");
const bin = (tool) => path.join(here, "..", "node_modules", ".bin", tool);
const run = (tool, args) =>
  execFileSync(bin(tool), ["-g", grammar, ...args], { stdio: "inherit", cwd: path.join(here, "..") });
run("vscode-tmgrammar-test", ["test/cases/*.rlgrid"]);
run("vscode-tmgrammar-snap", [...process.argv.slice(2), "test/scenarios/*.rlgrid"]);
