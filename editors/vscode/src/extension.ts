// The FrameScript extension: runs `fsc lsp` for FrameScript documents, and gives `.fs` files
// that VS Code opened as F# to FrameScript when their text is FrameScript (src/detect.ts).

import * as os from 'node:os';
import * as vscode from 'vscode';
import { LanguageClient, type LanguageClientOptions, type ServerOptions } from 'vscode-languageclient/node';
import { isFsPath, looksLikeFrameScript } from './detect';
import { findExecutable, resolveServerSetting } from './server';

const LANGUAGE_ID = 'framescript';

let client: LanguageClient | undefined;
// The start in progress, so that several documents opening at once start one server.
let starting: Promise<void> | undefined;
// Set when the server could not be started, so that every FrameScript file opened afterwards
// does not repeat the error; cleared by a change of the setting or the restart command.
let startFailed = false;
// Documents switched to FrameScript once: when the user sets one back to F#, VS Code reopens
// it as F#, and switching it again would undo the user's choice.
const switched = new Set<string>();

export function activate(context: vscode.ExtensionContext): void {
    context.subscriptions.push(
        vscode.workspace.onDidOpenTextDocument((doc) => void onOpen(doc)),
        vscode.workspace.onDidChangeConfiguration((e) => void onConfigurationChange(e)),
        vscode.commands.registerCommand('framescript.restartServer', () => restart(true)),
    );
    for (const doc of vscode.workspace.textDocuments) {
        void onOpen(doc);
    }
}

export async function deactivate(): Promise<void> {
    await stop();
}

async function onOpen(doc: vscode.TextDocument): Promise<void> {
    if (doc.languageId === LANGUAGE_ID) {
        await ensureStarted();
        return;
    }
    // The switch reopens the document as FrameScript, which comes back here and starts the server.
    await maybeSwitchToFrameScript(doc);
}

async function maybeSwitchToFrameScript(doc: vscode.TextDocument): Promise<void> {
    const key = doc.uri.toString();
    if (doc.languageId !== 'fsharp' || !isFsPath(doc.uri.path) || switched.has(key)) {
        return;
    }
    if (!vscode.workspace.getConfiguration('framescript', doc.uri).get<boolean>('detectFsFiles', true)) {
        return;
    }
    if (looksLikeFrameScript(doc.getText())) {
        switched.add(key);
        await vscode.languages.setTextDocumentLanguage(doc, LANGUAGE_ID);
    }
}

async function onConfigurationChange(e: vscode.ConfigurationChangeEvent): Promise<void> {
    if (e.affectsConfiguration('framescript.server.path')) {
        await restart(false);
    }
    if (e.affectsConfiguration('framescript.detectFsFiles')) {
        for (const doc of vscode.workspace.textDocuments) {
            await maybeSwitchToFrameScript(doc);
        }
    }
}

// The restart command starts the server even with no FrameScript file open (the user asked
// for it); a change of the setting only starts it again where it is needed.
async function restart(always: boolean): Promise<void> {
    const wasRunning = client !== undefined;
    await stop();
    startFailed = false;
    const needed = vscode.workspace.textDocuments.some((doc) => doc.languageId === LANGUAGE_ID);
    if (always || wasRunning || needed) {
        await ensureStarted();
    }
}

async function ensureStarted(): Promise<void> {
    if (client !== undefined || startFailed) {
        return;
    }
    starting ??= start().finally(() => {
        starting = undefined;
    });
    await starting;
}

async function start(): Promise<void> {
    const setting = vscode.workspace.getConfiguration('framescript').get<string>('server.path', 'fsc');
    const folder = vscode.workspace.workspaceFolders?.find((f) => f.uri.scheme === 'file')?.uri.fsPath;
    const command = findExecutable(resolveServerSetting(setting, folder, os.homedir()));
    if (command === undefined) {
        startFailed = true;
        // Not awaited: the start must not wait until the user dismisses the message.
        void reportMissingServer(setting);
        return;
    }
    // No `transport`: with TransportKind.stdio the client would append `--stdio`, which
    // `fsc lsp` does not take; without it the client still speaks over stdin and stdout.
    const serverOptions: ServerOptions = { command, args: ['lsp'] };
    const clientOptions: LanguageClientOptions = {
        documentSelector: [
            { scheme: 'file', language: LANGUAGE_ID },
            { scheme: 'untitled', language: LANGUAGE_ID },
        ],
    };
    try {
        // The id `framescript` makes the client read the `framescript.trace.server` setting.
        const candidate = new LanguageClient(LANGUAGE_ID, 'FrameScript', serverOptions, clientOptions);
        await candidate.start();
        client = candidate;
    } catch {
        // The client has already shown the error and logged it in the FrameScript output channel.
        startFailed = true;
    }
}

async function stop(): Promise<void> {
    // A start in progress finishes first, so that the client it makes is the one stopped here.
    if (starting !== undefined) {
        await starting;
    }
    const running = client;
    client = undefined;
    if (running?.needsStop()) {
        try {
            await running.stop();
        } catch {
            // The client logged the failure; a restart goes on with a new server regardless.
        }
    }
}

async function reportMissingServer(setting: string): Promise<void> {
    const open = 'Open Settings';
    const choice = await vscode.window.showErrorMessage(
        `FrameScript: cannot find the language server \`${setting}\`. Install it with ` +
            '`cargo install --path cli` from the FrameScript repository, or set `framescript.server.path`.',
        open,
    );
    if (choice === open) {
        await vscode.commands.executeCommand('workbench.action.openSettings', 'framescript.server.path');
    }
}
