// The manifest and the language configuration agree with each other and with the files
// they name; the indentation rules hold on the golden copies.

import * as assert from 'node:assert/strict';
import * as fs from 'node:fs';
import * as path from 'node:path';
import { test } from 'node:test';

const ROOT = path.join(__dirname, '..', '..', '..');
const readJson = (file: string) => JSON.parse(fs.readFileSync(path.join(ROOT, file), 'utf8'));
const manifest = readJson('package.json');

test('the language, its grammar and its configuration are wired together', () => {
    const [language] = manifest.contributes.languages;
    const [grammar] = manifest.contributes.grammars;
    assert.equal(language.id, 'framescript');
    assert.equal(grammar.language, 'framescript');
    assert.equal(grammar.scopeName, 'source.framescript');
    assert.equal(readJson(grammar.path).scopeName, grammar.scopeName);
    assert.ok(fs.existsSync(path.join(ROOT, language.configuration)));
    // `.fs` is left to F# on purpose (README.md, "F# and .fs").
    assert.equal(language.extensions, undefined);
    assert.ok(manifest.activationEvents.includes('onLanguage:fsharp'));
    const settings = manifest.contributes.configuration.properties;
    assert.equal(settings['framescript.server.path'].default, 'fsc');
    assert.equal(settings['framescript.detectFsFiles'].default, true);
});

test('every dependency is pinned to an exact version', () => {
    for (const deps of [manifest.dependencies, manifest.devDependencies]) {
        for (const [name, version] of Object.entries(deps)) {
            assert.match(version as string, /^\d+\.\d+\.\d+$/, name);
        }
    }
});

test('engines.vscode admits what vscode-languageclient and @types/vscode need', () => {
    const minimum = (range: string) => range.replace(/^\^/, '').split('.').map(Number);
    const ours = minimum(manifest.engines.vscode);
    const client = JSON.parse(
        fs.readFileSync(path.join(ROOT, 'node_modules', 'vscode-languageclient', 'package.json'), 'utf8'),
    );
    assert.deepEqual(ours, minimum(client.engines.vscode));
    assert.deepEqual(ours, minimum(manifest.devDependencies['@types/vscode']));
});

// Visual column of a line's first character, a tab advancing to the next multiple of 8 as
// in LANGUAGE.md section 2.
function indentOf(line: string): number {
    let column = 0;
    for (const c of line) {
        if (c === ' ') {
            column += 1;
        } else if (c === '\t') {
            column = (Math.floor(column / 8) + 1) * 8;
        } else {
            break;
        }
    }
    return column;
}

const rules = readJson('language-configuration.json').indentationRules;
const increase = new RegExp(rules.increaseIndentPattern);
const decrease = new RegExp(rules.decreaseIndentPattern);

test('indentation grows after the lines that open a block, and only those', () => {
    for (const line of [
        'human ako person with',
        'human ako person with   % people',
        '    type:',
        '    before(GoalA: goal, GoalB: goal):',
        '        if_needed',
        '        if_replaced',
        '        if_new /* then */',
        '                if this buriedness == buried then',
        'frame(h1, [human], [',
    ]) {
        assert.ok(increase.test(line), line);
    }
    // The canonical layout (LANGUAGE.md 4.2) puts the rules of an except chain at the column
    // of their `except`, so `except` alone on its line does not grow the indentation.
    for (const line of [
        '                except',
        '% a comment with',
        '    % a comment ending in a colon:',
        '            if true then none because case0',
        '        range [non_buried, buried]',
        '                else',
        '                else explore',
        'rescueGoal ako goal;',
        '    then scout because building1',
        'frame(h1, [human], [buriedness: buried]);',
    ]) {
        assert.ok(!increase.test(line), line);
    }
    assert.ok(decrease.test('    ]);'));
    assert.ok(decrease.test(')'));
    assert.ok(!decrease.test('    range [a, b]'));
});

test('on the golden copies, every line that grows the indentation is followed by a deeper one', () => {
    const dir = path.join(ROOT, 'test', 'snap');
    let opened = 0;
    for (const file of fs.readdirSync(dir).filter((f) => f.endsWith('.fs'))) {
        const lines = fs.readFileSync(path.join(dir, file), 'utf8').split('\n');
        lines.forEach((line, i) => {
            if (!increase.test(line)) {
                return;
            }
            opened += 1;
            const next = lines.slice(i + 1).find((l) => l.trim() !== '');
            assert.ok(next !== undefined && indentOf(next) > indentOf(line), `${file}:${i + 1}: ${line}`);
        });
    }
    assert.ok(opened >= 20, `only ${opened} lines open a block`);
});

test('a word is a name or a number', () => {
    const word = new RegExp(readJson('language-configuration.json').wordPattern, 'g');
    assert.deepEqual('if_needed case_brigade_1 -2.5 GoalA'.match(word), ['if_needed', 'case_brigade_1', '-2.5', 'GoalA']);
});
