// The VS Code client: starts `rlscript lsp` (the binary named by `rlscript.path`) for
// `.rlgrid` files. Everything else (diagnostics, hover, completion, formatting, quick
// fixes) comes from the server; highlighting is the TextMate grammar in syntaxes/.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("rlscript").get("path") || "rlscript";
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "rlscript",
    "rlscript",
    { run: server, debug: server },
    { documentSelector: [{ language: "rlgrid" }] }
  );
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
