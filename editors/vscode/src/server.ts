// Where the language server executable is, from the `framescript.server.path` setting.
// Kept apart from extension.ts (no `vscode` import) so that the unit tests run it under Node.

import * as fs from 'node:fs';
import * as path from 'node:path';

// The setting as a path: `~/` is the home directory; a relative path with a directory part
// (`target/debug/fsc`) is relative to the workspace folder, since the extension host's own
// working directory means nothing to the user; a bare name (`fsc`) stays a name for PATH.
export function resolveServerSetting(setting: string, workspaceFolder: string | undefined, home: string): string {
    const value = setting.trim() === '' ? 'fsc' : setting.trim();
    if (value === '~') {
        return home;
    }
    if (value.startsWith('~/') || value.startsWith('~\\')) {
        return path.join(home, value.slice(2));
    }
    if (path.isAbsolute(value)) {
        return value;
    }
    if (hasDirectory(value) && workspaceFolder !== undefined) {
        return path.join(workspaceFolder, value);
    }
    return value;
}

function hasDirectory(value: string): boolean {
    return value.includes('/') || (process.platform === 'win32' && value.includes('\\'));
}

// The executable file a command names, searched on PATH (with PATHEXT on Windows) when it is
// a bare name, or undefined when there is none. Looking first lets the extension say
// "install fsc or set framescript.server.path" instead of a bare spawn ENOENT.
export function findExecutable(command: string, env: NodeJS.ProcessEnv = process.env): string | undefined {
    // On Windows a name without extension is tried last: a file `fsc` beside `fsc.exe` is
    // usually a shell script that cannot be spawned directly.
    const extensions =
        process.platform === 'win32'
            ? [...(env.PATHEXT ?? '.COM;.EXE;.BAT;.CMD').split(';').filter((e) => e !== ''), '']
            : [''];
    const firstExecutable = (base: string) => extensions.map((ext) => base + ext).find(isExecutableFile);
    if (path.isAbsolute(command) || hasDirectory(command)) {
        return firstExecutable(command);
    }
    for (const dir of (env.PATH ?? env.Path ?? '').split(path.delimiter)) {
        if (dir === '') {
            continue;
        }
        const found = firstExecutable(path.join(dir, command));
        if (found !== undefined) {
            return found;
        }
    }
    return undefined;
}

function isExecutableFile(file: string): boolean {
    try {
        if (!fs.statSync(file).isFile()) {
            return false;
        }
        // Windows has no execute bit: existing with a PATHEXT extension is what counts.
        fs.accessSync(file, process.platform === 'win32' ? fs.constants.F_OK : fs.constants.X_OK);
        return true;
    } catch {
        return false;
    }
}
