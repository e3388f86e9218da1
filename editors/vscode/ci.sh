#!/usr/bin/env bash
# Builds and tests the VS Code extension from a clean checkout, as CI runs it: the pinned
# tools from package-lock.json, every test, then the .vsix. Any failure stops it non-zero.
# Works from anywhere (bash editors/vscode/ci.sh from the repository root, say).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")"
started=$SECONDS
version=$(node -p "require('./package.json').version")
vsix="framescript-${version}.vsix"
# A package left by an earlier run must not pass for this run's.
rm -f "$vsix"

# npm ci, not npm install: it installs exactly the lock file and fails if package.json and
# the lock file disagree.
npm ci --no-audit --no-fund
npm test

npm run package
if [[ ! -s "$vsix" ]]; then
    echo "ci.sh: $vsix was not written" >&2
    exit 1
fi
# What VS Code loads must be in the package: `vsce ls` lists what .vscodeignore lets into it.
listing=$(node_modules/.bin/vsce ls --no-dependencies)
for entry in package.json dist/extension.js syntaxes/framescript.tmLanguage.json language-configuration.json \
    README.md LICENSE; do
    if ! grep -qx "$entry" <<<"$listing"; then
        echo "ci.sh: $vsix lacks $entry" >&2
        exit 1
    fi
done

echo "ci.sh: $vsix built and tested in $((SECONDS - started)) s"
