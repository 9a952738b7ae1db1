// The friq extension: the `frb` language (package.json, the grammar in syntaxes/) and a
// client that starts `friq lsp` (the command of the setting `friq.path`) for every .frb file.
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("friq").get("path") || "friq";
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "friq",
    "friq",
    { run: server, debug: server },
    { documentSelector: [{ language: "frb" }] }
  );
  context.subscriptions.push(client);
  return client.start().catch((error) => {
    vscode.window.showErrorMessage(
      `friq lsp did not start (${error.message}): install friq or set \`friq.path\``
    );
  });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
