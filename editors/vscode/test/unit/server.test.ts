// Where `framescript.server.path` points (src/server.ts).

import * as assert from 'node:assert/strict';
import * as fs from 'node:fs';
import * as os from 'node:os';
import * as path from 'node:path';
import { test } from 'node:test';
import { findExecutable, resolveServerSetting } from '../../src/server';

test('the setting as a path', () => {
    const home = '/home/ada';
    assert.equal(resolveServerSetting('fsc', '/ws', home), 'fsc');
    assert.equal(resolveServerSetting('', '/ws', home), 'fsc');
    assert.equal(resolveServerSetting('  fsc-dev  ', '/ws', home), 'fsc-dev');
    assert.equal(resolveServerSetting('/opt/fs/bin/fsc', '/ws', home), '/opt/fs/bin/fsc');
    assert.equal(resolveServerSetting('~/.cargo/bin/fsc', '/ws', home), '/home/ada/.cargo/bin/fsc');
    assert.equal(resolveServerSetting('target/debug/fsc', '/ws', home), '/ws/target/debug/fsc');
    assert.equal(resolveServerSetting('./fsc', '/ws', home), '/ws/fsc');
    assert.equal(resolveServerSetting('target/debug/fsc', undefined, home), 'target/debug/fsc');
});

test('the executable is found on PATH or by its path, and only if it can run', (t) => {
    if (process.platform === 'win32') {
        t.skip('execute bits are a POSIX matter');
        return;
    }
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'framescript-test-'));
    t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
    const bin = path.join(dir, 'bin');
    fs.mkdirSync(bin);
    fs.writeFileSync(path.join(bin, 'fsc'), '#!/bin/sh\n', { mode: 0o755 });
    fs.writeFileSync(path.join(bin, 'notes'), 'not a program\n', { mode: 0o644 });
    fs.mkdirSync(path.join(bin, 'tool'));
    const env = { PATH: ['', path.join(dir, 'missing'), bin].join(path.delimiter) };

    assert.equal(findExecutable('fsc', env), path.join(bin, 'fsc'));
    assert.equal(findExecutable(path.join(bin, 'fsc'), env), path.join(bin, 'fsc'));
    assert.equal(findExecutable('notes', env), undefined);
    assert.equal(findExecutable('tool', env), undefined);
    assert.equal(findExecutable('fsc-missing', env), undefined);
    assert.equal(findExecutable('fsc', { PATH: '' }), undefined);
    assert.equal(findExecutable(path.join(dir, 'missing', 'fsc'), env), undefined);
});
