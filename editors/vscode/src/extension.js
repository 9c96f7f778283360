// The LRP extension: the TextMate grammar does the colours; this starts `lrp lsp` (the
// language server of the lrp Python package) for diagnostics, outline, navigation, rename,
// hover and completion. Configure the program with the lrp.server.command setting.
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const settings = vscode.workspace.getConfiguration("lrp");
  const command = settings.get("server.command", "lrp");
  const args = settings.get("server.args", ["lsp"]);
  const server = { command, args, transport: TransportKind.stdio };
  client = new LanguageClient(
    "lrp",
    "LRP language server",
    { run: server, debug: server },
    {
      documentSelector: [{ scheme: "file", language: "lrp" }, { scheme: "untitled", language: "lrp" }],
      synchronize: { fileEvents: vscode.workspace.createFileSystemWatcher("**/*.lrp") },
    },
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start().catch((error) => {
    vscode.window.showErrorMessage(
      `LRP: cannot start '${command} ${args.join(" ")}' (${error.message}). ` +
        "Install lrp (pip install lrp) or set lrp.server.command to its path.",
    );
  });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
