// Telling a FrameScript `.fs` file from an F# one by its first significant line.
//
// VS Code's built-in F# support claims `.fs`, and VS Code looks at a language's `firstLine`
// pattern only when no extension matches (languagesAssociations.ts: user associations, then
// registered file names, patterns and extensions, then the first line). So the extension
// leaves `.fs` to F# and switches a document to FrameScript when its text says so.

// How far to look for the first significant line: a file that opens with more blank lines
// than this is not worth reading further.
const MAX_LINES = 200;

const FRAME_DECLARATION = /^[a-z][A-Za-z0-9_]*\s+ako\b/;
const INSTANCE_OR_CASE = /^(?:frame|case)\s*\(/;

// True when the first line that is not blank opens a FrameScript construct that F# cannot
// start a file with: a `%` line comment, a `/*` block comment (F# writes `//` and `(*`),
// a frame declaration `NAME ako`, or an instance `frame(` or cornerstone case `case(`.
export function looksLikeFrameScript(text: string): boolean {
    const body = text.startsWith('\uFEFF') ? text.slice(1) : text;
    const lines = body.split(/\r?\n/, MAX_LINES);
    for (const raw of lines) {
        const line = raw.trimStart();
        if (line === '') {
            continue;
        }
        return (
            line.startsWith('%') ||
            line.startsWith('/*') ||
            FRAME_DECLARATION.test(line) ||
            INSTANCE_OR_CASE.test(line)
        );
    }
    return false;
}

// The `.fs` files to look at: F#'s signature (`.fsi`) and script (`.fsx`, `.fsscript`)
// files are F#'s alone.
export function isFsPath(path: string): boolean {
    return path.toLowerCase().endsWith('.fs');
}
