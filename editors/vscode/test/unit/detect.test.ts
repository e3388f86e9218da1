// The F# / FrameScript decision for `.fs` files (src/detect.ts), on the FrameScript files of
// the grammar tests and on the ways F# files begin.

import * as assert from 'node:assert/strict';
import * as fs from 'node:fs';
import * as path from 'node:path';
import { test } from 'node:test';
import { isFsPath, looksLikeFrameScript } from '../../src/detect';

// out/test/unit/ -> the extension folder.
const ROOT = path.join(__dirname, '..', '..', '..');

function frameScriptFiles(): string[] {
    return ['test/snap', 'test/grammar'].flatMap((dir) =>
        fs
            .readdirSync(path.join(ROOT, dir))
            .filter((f) => f.endsWith('.fs'))
            .map((f) => path.join(ROOT, dir, f)),
    );
}

test('every FrameScript test file is taken for FrameScript', () => {
    const files = frameScriptFiles();
    assert.ok(files.length >= 7, `found ${files.length} files`);
    for (const file of files) {
        assert.ok(looksLikeFrameScript(fs.readFileSync(file, 'utf8')), file);
    }
});

test('the first significant line decides', () => {
    const yes = [
        '% a comment\nhuman ako object with\n',
        '\n\n   \nhuman ako object with\n',
        'rescueGoal ako goal;\n',
        'medic ako [human, rescuer];',
        '/* a block\n comment */\nx ako y;',
        'frame(b1, [building], [fieryness: burning]);',
        'case (c1, [human], []);',
        '\uFEFF% with a byte order mark\r\nx ako y;\r\n',
        '\t  frame(x, [y]);',
    ];
    for (const text of yes) {
        assert.equal(looksLikeFrameScript(text), true, JSON.stringify(text));
    }
});

test('F# files stay F#', () => {
    const no = [
        'module Program\n\nlet x = 1\n',
        'namespace Rescue\n\ntype Human = { Ako: int }\n',
        '// a comment\nlet frame = 1\n',
        '(* a block comment *)\nopen System\n',
        '#if INTERACTIVE\n#r "nuget: FSharp.Data"\n#endif\n',
        '[<EntryPoint>]\nlet main argv = 0\n',
        'open System\n% not reached\n',
        'let human ako = 1\n',
        'type Frame(x: int) = member _.X = x\n',
        '',
        '\n  \n\t\n',
    ];
    for (const text of no) {
        assert.equal(looksLikeFrameScript(text), false, JSON.stringify(text));
    }
});

test('only .fs files are looked at', () => {
    assert.equal(isFsPath('/kb/rescue_goals.fs'), true);
    assert.equal(isFsPath('C:\\KB\\ROADS.FS'), true);
    assert.equal(isFsPath('/src/Library.fsi'), false);
    assert.equal(isFsPath('/src/build.fsx'), false);
    assert.equal(isFsPath('/src/run.fsscript'), false);
    assert.equal(isFsPath('/src/fs'), false);
});
