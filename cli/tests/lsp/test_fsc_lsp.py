"""`fsc lsp` driven end to end by pytest-lsp, a real LSP client, on the golden files.

The sequence is the one an editor goes through: initialize, didOpen and didChange with the
diagnostics they publish, hover, definition, references, rename, completion, formatting, then
shutdown. `FSC` is the fsc binary under test and `GOLDEN` the golden files' folder
(cli/tests/lsp.rs sets both)."""

import os
import pathlib
import subprocess
import tempfile

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities

FSC = os.environ["FSC"]
GOLDEN = pathlib.Path(os.environ["GOLDEN"])
RESCUE = GOLDEN / "rescue_goals.fs"
URI = RESCUE.as_uri()


@pytest_lsp.fixture(config=ClientServerConfig(server_command=[FSC, "lsp"]))
async def client(lsp_client: LanguageClient):
    params = types.InitializeParams(capabilities=client_capabilities("visual-studio-code"))
    result = await lsp_client.initialize_session(params)
    assert result.server_info.name == "fsc lsp"
    yield
    await lsp_client.shutdown_session()


def position(text: str, needle: str, nth: int = 0, into: int = 0) -> types.Position:
    """The position `into` characters inside the `nth` occurrence of `needle`."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    at += into
    line = text.count("\n", 0, at)
    column = at - (text.rfind("\n", 0, at) + 1)
    return types.Position(line=line, character=column)


def apply(text: str, edits: list[types.TextEdit]) -> str:
    """The text after the edits (which do not overlap), applied from the last."""
    lines = text.split("\n")
    starts = [0]
    for line in lines[:-1]:
        starts.append(starts[-1] + len(line) + 1)

    def offset(p: types.Position) -> int:
        return starts[p.line] + p.character

    for e in sorted(edits, key=lambda e: offset(e.range.start), reverse=True):
        text = text[: offset(e.range.start)] + e.new_text + text[offset(e.range.end) :]
    return text


async def open_file(client: LanguageClient, text: str, version: int = 1):
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=URI, language_id="framescript", version=version, text=text)
        )
    )
    await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)


async def hover(client: LanguageClient, text: str, needle: str, nth: int = 0, into: int = 0) -> str:
    result = await client.text_document_hover_async(
        types.HoverParams(text_document=types.TextDocumentIdentifier(uri=URI), position=position(text, needle, nth, into))
    )
    assert result is not None, f"no hover on {needle!r}"
    return result.contents.value


@pytest.mark.asyncio
async def test_the_whole_sequence(client: LanguageClient):
    text = RESCUE.read_text()
    await open_file(client, text)
    assert list(client.diagnostics[URI]) == []

    # An edit that breaks a value: the diagnostic of `fsc check`, with its help.
    broken = text.replace("this buriedness == buried then", "this buriedness == burried then")
    start = position(text, "buried then", into=0)
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=URI, version=2),
            content_changes=[
                types.TextDocumentContentChangePartial(
                    range=types.Range(start=start, end=types.Position(line=start.line, character=start.character + 6)),
                    text="burried",
                )
            ],
        )
    )
    await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    [d] = client.diagnostics[URI]
    assert d.code == "E0211"
    assert d.message == (
        "`burried` is not in the range of slot `buriedness`\n"
        "`buriedness` is one of [non_buried, buried]\n"
        "help: did you mean `buried`?"
    )
    assert d.range == types.Range(start=position(broken, "burried"), end=position(broken, "burried", into=7))

    # Its quick fix puts the name it meant in.
    actions = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=types.TextDocumentIdentifier(uri=URI),
            range=d.range,
            context=types.CodeActionContext(diagnostics=[d]),
        )
    )
    assert [a.title for a in actions] == ["replace `burried` with `buried`"]
    assert apply(broken, actions[0].edit.changes[URI]) == text

    # A conclusion outside its range: the nearest value, or the value added to the range.
    outside = text.replace("unbury because case_brigade_1", "unbuyr because case_brigade_1")
    await change_all(client, outside, 3)
    [d] = client.diagnostics[URI]
    assert d.code == "E0220"
    actions = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=types.TextDocumentIdentifier(uri=URI), range=d.range, context=types.CodeActionContext(diagnostics=[d])
        )
    )
    assert [a.title for a in actions] == ["replace `unbuyr` with `unbury`", "add `unbuyr` to the range of slot `goal`"]
    assert apply(outside, actions[0].edit.changes[URI]) == text
    assert apply(outside, actions[1].edit.changes[URI]) == outside.replace("range [none, unbury]", "range [none, unbury, unbuyr]")

    # Mended again, with the whole text.
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=URI, version=4),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )
    await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    assert list(client.diagnostics[URI]) == []

    # Hover: a slot, a value, a rule, an instance and a case.
    slot = await hover(client, text, "this buriedness", into=6)
    assert slot.startswith("slot `buriedness` of `person`\n\nrange: one of [non_buried, buried]")
    value = await hover(client, text, "unbury because")
    assert value == (
        "value `unbury`, admitted by\n\n"
        "- `human.goal`: [none, unbury]\n"
        "- `commander.goal`: [do_nothing, unbury, explore]"
    )
    rule = await hover(client, text, "if this buriedness")
    assert rule.startswith("rule 2 of `human.goal`, as explanations number it")
    assert "cornerstone case `case_brigade_1`:\n\n- `buriedness`: `buried`\n- `health`: `injured`\n- `type`: `agent`" in rule
    instance = await hover(client, text, "human_937073426")
    assert "| `goal` | `unbury`, by rule 2 |" in instance
    assert "| `buriedness` | `buried`, stored |" in instance

    # Definition: a parent frame, and the case a `because` names.
    result = await client.text_document_definition_async(
        types.DefinitionParams(
            text_document=types.TextDocumentIdentifier(uri=URI), position=position(text, "ako person", into=4)
        )
    )
    assert [loc.range.start for loc in result] == [position(text, "person ako")]
    result = await client.text_document_definition_async(
        types.DefinitionParams(
            text_document=types.TextDocumentIdentifier(uri=URI), position=position(text, "because case_brigade_1", into=8)
        )
    )
    assert [loc.range.start for loc in result] == [position(text, "case_brigade_1, [human]")]

    # References of person's slot `buriedness`: its declaration, the rule, rdr_frame, and the
    # instances and the case that store it.
    result = await client.text_document_references_async(
        types.ReferenceParams(
            text_document=types.TextDocumentIdentifier(uri=URI),
            position=position(text, "buriedness:"),
            context=types.ReferenceContext(include_declaration=True),
        )
    )
    starts = sorted((loc.range.start.line, loc.range.start.character) for loc in result)
    expected = [position(text, "buriedness", nth=n) for n in range(6)]
    assert starts == [(p.line, p.character) for p in expected]

    # Rename the value `buried`: every range that holds it and every use.
    result = await client.text_document_rename_async(
        types.RenameParams(
            text_document=types.TextDocumentIdentifier(uri=URI), position=position(text, "== buried", into=3), new_name="trapped"
        )
    )
    renamed = apply(text, result.changes[URI])
    assert renamed == text.replace(", buried]", ", trapped]").replace("== buried", "== trapped").replace(
        "buriedness: buried", "buriedness: trapped"
    ).replace("and buried(P)", "and trapped(P)")
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "renamed.fs"
        path.write_text(renamed)
        check = subprocess.run([FSC, "check", str(path)], text=True, capture_output=True)
        assert check.returncode == 0, check.stderr

    # Completion: slots after `this`, values after `==`, frames after `ako`.
    probe = text.replace("if this buriedness == buried then", "if this  then", 1)
    await change_all(client, probe, 5)
    items = await complete(client, probe, "if this  then", into=8)
    assert labels(items) == ["type", "health", "goal", "buriedness"]
    probe = text.replace("if this buriedness == buried then", "if this buriedness ==  then", 1)
    await change_all(client, probe, 6)
    items = await complete(client, probe, "==  then", into=3)
    assert labels(items) == ["non_buried", "buried"]
    probe = text.replace("human ako person with", "human ako  with", 1)
    await change_all(client, probe, 7)
    items = await complete(client, probe, "ako  with", into=4)
    assert set(labels(items)) >= {"object", "person", "human", "commander"}

    # Formatting: the edits give what `fsc fmt` prints.
    messy = text.replace("human ako person with", "human   ako   person   with").replace("    type:", "      type:", 1)
    await change_all(client, messy, 8)
    edits = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=types.TextDocumentIdentifier(uri=URI),
            options=types.FormattingOptions(tab_size=4, insert_spaces=True),
        )
    )
    canonical = subprocess.run([FSC, "fmt", str(RESCUE)], text=True, capture_output=True, check=True).stdout
    assert apply(messy, edits) == canonical


@pytest.mark.asyncio
async def test_symbols_tokens_folding_and_rule_numbers(client: LanguageClient):
    text = RESCUE.read_text()
    await open_file(client, text)
    doc = types.TextDocumentIdentifier(uri=URI)

    symbols = await client.text_document_document_symbol_async(types.DocumentSymbolParams(text_document=doc))
    assert [s.name for s in symbols] == ["person", "human", "commander", "human_937073426", "human_1", "centre_1", "case_brigade_1"]
    human = symbols[1]
    assert [s.name for s in human.children] == ["type", "health", "goal"]
    assert [r.name for r in human.children[2].children] == ["rule 1", "rule 2"]
    assert human.children[2].children[1].detail == "if this buriedness == buried then unbury because case_brigade_1"

    found = await client.workspace_symbol_async(types.WorkspaceSymbolParams(query="brigade"))
    assert [s.name for s in found] == ["case_brigade_1"]

    # Semantic tokens, decoded: what each name is.
    result = await client.text_document_semantic_tokens_full_async(types.SemanticTokensParams(text_document=doc))
    kinds = {}
    line = column = 0
    data = result.data
    lines = text.split("\n")
    for i in range(0, len(data), 5):
        dl, ds, length, kind, modifiers = data[i : i + 5]
        line += dl
        column = column + ds if dl == 0 else ds
        kinds.setdefault(lines[line][column : column + length], set()).add((kind, modifiers))
    TYPES = ["keyword", "number", "string", "operator", "parameter", "comment", "class", "property", "enumMember", "variable"]
    named = {word: {(TYPES[k], m) for k, m in v} for word, v in kinds.items()}
    assert named["person"] == {("class", 1), ("class", 0)}
    assert named["buriedness"] == {("property", 1), ("property", 0)}
    assert named["unbury"] == {("enumMember", 1), ("enumMember", 0)}
    assert named["case_brigade_1"] == {("variable", 2), ("variable", 3)}
    assert named["except"] == {("keyword", 0)}
    assert named["P"] == {("parameter", 0)}
    assert ("comment", 0) in named["% LANGUAGE.md 9.1 and 9.2: people, humans and the goal of a human."]

    folds = await client.text_document_folding_range_async(types.FoldingRangeParams(text_document=doc))
    human_line = position(text, "human ako").line
    assert any(f.start_line == human_line and f.end_line == position(text, "rdr_frame").line for f in folds)

    hints = await client.text_document_inlay_hint_async(
        types.InlayHintParams(text_document=doc, range=types.Range(start=types.Position(line=0, character=0), end=position(text, "frame(human_937073426")))
    )
    assert [(h.position.line, h.label) for h in hints] == [
        (position(text, "if true then none").line, "1:"),
        (position(text, "if this buriedness").line, "2:"),
        (position(text, "if true then do_nothing").line, "1:"),
        (position(text, "if exists").line, "2:"),
        (position(text, "else explore").line, "3:"),
    ]


async def change_all(client: LanguageClient, text: str, version: int):
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=URI, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )
    await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)


async def complete(client: LanguageClient, text: str, needle: str, into: int):
    result = await client.text_document_completion_async(
        types.CompletionParams(text_document=types.TextDocumentIdentifier(uri=URI), position=position(text, needle, into=into))
    )
    return result if isinstance(result, list) else result.items


def labels(items) -> list[str]:
    return [i.label for i in items]
