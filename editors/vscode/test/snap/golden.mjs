// The snapshot tests read the repository's own golden files: each `NAME.fs.snap` here is the
// tokens of `tests/golden/NAME.fs`, copied in beside it before the run (the tool reads its
// inputs from one folder), so the grammar is checked against the files the compiler checks.
import { copyFileSync, readdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const golden = join(here, '..', '..', '..', '..', 'tests', 'golden');
for (const snap of readdirSync(here).filter((f) => f.endsWith('.fs.snap'))) {
    const name = snap.slice(0, -'.snap'.length);
    copyFileSync(join(golden, name), join(here, name));
}
