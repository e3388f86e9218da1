//! The server's loop: one message at a time, read, answered, and the diagnostics of every
//! changed file published. Requests it does not know get `MethodNotFound`, requests whose
//! parameters do not fit get `InvalidParams`; neither stops it.

use crate::document::Document;
use crate::position::Encoding;
use crate::transport::{self, Incoming};
use crate::{actions, completion, diagnostics, folding, formatting, hover, inlay, navigation, semantic};
use lsp_server::{ErrorCode, Message, Notification, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Exit, Notification as _, PublishDiagnostics,
};
use lsp_types::request::{
    CodeActionRequest, Completion, DocumentSymbolRequest, FoldingRangeRequest, Formatting, GotoDefinition,
    HoverRequest, Initialize, InlayHintRequest, PrepareRenameRequest, RangeFormatting, References, Rename,
    Request as _, SemanticTokensFullRequest, Shutdown, WorkspaceSymbolRequest,
};
use lsp_types::{
    CompletionOptions, GotoDefinitionResponse, Hover, HoverContents, HoverProviderCapability, InitializeParams,
    InitializeResult, MarkupContent, MarkupKind, OneOf, PositionEncodingKind, PublishDiagnosticsParams, RenameOptions,
    ServerCapabilities, ServerInfo, TextDocumentSyncCapability, TextDocumentSyncKind, TextDocumentSyncOptions,
    TextDocumentSyncSaveOptions, Uri, WorkDoneProgressOptions, WorkspaceEdit,
};
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, HashMap};
use std::io::{self, BufRead, Write};

pub struct Server {
    documents: BTreeMap<String, (Uri, Document)>,
    encoding: Encoding,
    shutting_down: bool,
}

/// How the session ended.
#[derive(Debug, PartialEq, Eq)]
pub enum Ended {
    /// `exit` after `shutdown`.
    Cleanly,
    /// `exit` without `shutdown`, or the input closed.
    Abruptly,
}

/// A request's answer.
type Answer = Result<serde_json::Value, (ErrorCode, String)>;

impl Server {
    pub fn new() -> Server {
        Server { documents: BTreeMap::new(), encoding: Encoding::Utf16, shutting_down: false }
    }

    /// Serves one client until `exit` or the end of its input.
    pub fn serve(&mut self, input: &mut impl BufRead, output: &mut impl Write) -> io::Result<Ended> {
        while let Some(incoming) = transport::read(input)? {
            let message = match incoming {
                Incoming::Message(m) => m,
                Incoming::Invalid(error) => {
                    transport::write(output, &Message::Response(error))?;
                    continue;
                }
            };
            match message {
                Message::Request(request) => {
                    let id = request.id.clone();
                    // A bug in one feature answers that request with an error; it does not take
                    // the editor's server down.
                    let answer = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.request(request)))
                        .unwrap_or_else(|_| {
                            Err((ErrorCode::InternalError, "the server failed on this request".into()))
                        });
                    let response = match answer {
                        Ok(value) => Response::new_ok(id, value),
                        Err((code, text)) => Response::new_err(id, code as i32, text),
                    };
                    transport::write(output, &Message::Response(response))?;
                }
                Message::Notification(n) if n.method == Exit::METHOD => {
                    return Ok(if self.shutting_down { Ended::Cleanly } else { Ended::Abruptly });
                }
                Message::Notification(n) => {
                    let published = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.notification(n)))
                        .unwrap_or_default();
                    for published in published {
                        transport::write(output, &Message::Notification(published))?;
                    }
                }
                // The server sends no requests, so a response is not for it.
                Message::Response(_) => {}
            }
        }
        Ok(Ended::Abruptly)
    }

    fn request(&mut self, request: Request) -> Answer {
        let Request { method, params, .. } = request;
        if self.shutting_down && method != Shutdown::METHOD {
            return Err((ErrorCode::InvalidRequest, "the server is shutting down".into()));
        }
        let encoding = self.encoding;
        match method.as_str() {
            Initialize::METHOD => {
                let params: InitializeParams = parse(params)?;
                self.encoding = negotiate(&params);
                to_value(self.capabilities())
            }
            Shutdown::METHOD => {
                self.shutting_down = true;
                Ok(serde_json::Value::Null)
            }
            HoverRequest::METHOD => {
                let p: lsp_types::HoverParams = parse(params)?;
                let (doc, offset) = self.at(&p.text_document_position_params)?;
                let hover = hover::hover(doc, offset).map(|text| Hover {
                    contents: HoverContents::Markup(MarkupContent { kind: MarkupKind::Markdown, value: text }),
                    range: doc.index.at(offset).map(|o| doc.range(o.span, encoding)),
                });
                to_value(hover)
            }
            GotoDefinition::METHOD => {
                let p: lsp_types::GotoDefinitionParams = parse(params)?;
                let uri = p.text_document_position_params.text_document.uri.clone();
                let (doc, offset) = self.at(&p.text_document_position_params)?;
                let found = navigation::definition(&uri, doc, offset, encoding);
                to_value((!found.is_empty()).then_some(GotoDefinitionResponse::Array(found)))
            }
            References::METHOD => {
                let p: lsp_types::ReferenceParams = parse(params)?;
                let uri = p.text_document_position.text_document.uri.clone();
                let (doc, offset) = self.at(&p.text_document_position)?;
                to_value(navigation::references(&uri, doc, offset, p.context.include_declaration, encoding))
            }
            PrepareRenameRequest::METHOD => {
                let p: lsp_types::TextDocumentPositionParams = parse(params)?;
                let (doc, offset) = self.at(&p)?;
                to_value(navigation::prepare_rename(doc, offset, encoding))
            }
            Rename::METHOD => {
                let p: lsp_types::RenameParams = parse(params)?;
                let uri = p.text_document_position.text_document.uri.clone();
                let (doc, offset) = self.at(&p.text_document_position)?;
                let edits = navigation::rename(doc, offset, &p.new_name, encoding)
                    .map_err(|why| (ErrorCode::RequestFailed, why))?;
                // `WorkspaceEdit` keys its changes by `Uri`, whose cache clippy sees as mutable; the
                // key is never changed while in the map.
                #[allow(clippy::mutable_key_type)]
                let changes = HashMap::from([(uri, edits)]);
                to_value(WorkspaceEdit { changes: Some(changes), ..WorkspaceEdit::default() })
            }
            Completion::METHOD => {
                let p: lsp_types::CompletionParams = parse(params)?;
                let (doc, offset) = self.at(&p.text_document_position)?;
                to_value(completion::complete(doc, offset))
            }
            Formatting::METHOD => {
                let p: lsp_types::DocumentFormattingParams = parse(params)?;
                let doc = self.document(&p.text_document.uri)?;
                formatting::format(doc, None, encoding)
                    .map_err(|why| (ErrorCode::RequestFailed, why))
                    .and_then(to_value)
            }
            RangeFormatting::METHOD => {
                let p: lsp_types::DocumentRangeFormattingParams = parse(params)?;
                let doc = self.document(&p.text_document.uri)?;
                formatting::format(doc, Some(p.range), encoding)
                    .map_err(|why| (ErrorCode::RequestFailed, why))
                    .and_then(to_value)
            }
            DocumentSymbolRequest::METHOD => {
                let p: lsp_types::DocumentSymbolParams = parse(params)?;
                let doc = self.document(&p.text_document.uri)?;
                to_value(navigation::document_symbols(doc, encoding))
            }
            WorkspaceSymbolRequest::METHOD => {
                let p: lsp_types::WorkspaceSymbolParams = parse(params)?;
                let docs = self.documents.values().map(|(uri, doc)| (uri, doc));
                to_value(navigation::workspace_symbols(docs, &p.query, encoding))
            }
            CodeActionRequest::METHOD => {
                let p: lsp_types::CodeActionParams = parse(params)?;
                let doc = self.document(&p.text_document.uri)?;
                to_value(actions::quick_fixes(&p.text_document.uri, doc, p.range, encoding))
            }
            SemanticTokensFullRequest::METHOD => {
                let p: lsp_types::SemanticTokensParams = parse(params)?;
                let doc = self.document(&p.text_document.uri)?;
                let data = semantic::tokens(doc, encoding);
                to_value(lsp_types::SemanticTokens { result_id: None, data })
            }
            FoldingRangeRequest::METHOD => {
                let p: lsp_types::FoldingRangeParams = parse(params)?;
                let doc = self.document(&p.text_document.uri)?;
                to_value(folding::ranges(doc, encoding))
            }
            InlayHintRequest::METHOD => {
                let p: lsp_types::InlayHintParams = parse(params)?;
                let doc = self.document(&p.text_document.uri)?;
                to_value(inlay::hints(doc, p.range, encoding))
            }
            _ => Err((ErrorCode::MethodNotFound, format!("`{method}` is not served"))),
        }
    }

    /// Handles a notification; gives the diagnostics to publish.
    fn notification(&mut self, n: Notification) -> Vec<Notification> {
        let Notification { method, params } = n;
        match method.as_str() {
            DidOpenTextDocument::METHOD => {
                let Ok(p) = parse::<lsp_types::DidOpenTextDocumentParams>(params) else { return Vec::new() };
                let doc = Document::new(p.text_document.text, p.text_document.version);
                self.put(p.text_document.uri, doc)
            }
            DidChangeTextDocument::METHOD => {
                let Ok(p) = parse::<lsp_types::DidChangeTextDocumentParams>(params) else { return Vec::new() };
                let Some((_, doc)) = self.documents.remove(p.text_document.uri.as_str()) else { return Vec::new() };
                let doc = doc.changed(p.content_changes, p.text_document.version, self.encoding);
                self.put(p.text_document.uri, doc)
            }
            DidCloseTextDocument::METHOD => {
                let Ok(p) = parse::<lsp_types::DidCloseTextDocumentParams>(params) else { return Vec::new() };
                self.documents.remove(p.text_document.uri.as_str());
                // Clear what was shown for the file.
                vec![publish(p.text_document.uri, Vec::new(), None)]
            }
            _ => Vec::new(),
        }
    }

    fn put(&mut self, uri: Uri, doc: Document) -> Vec<Notification> {
        let published = publish(uri.clone(), diagnostics::all(&uri, &doc, self.encoding), Some(doc.version));
        self.documents.insert(uri.as_str().to_string(), (uri, doc));
        vec![published]
    }

    fn document(&self, uri: &Uri) -> Result<&Document, (ErrorCode, String)> {
        self.documents
            .get(uri.as_str())
            .map(|(_, d)| d)
            .ok_or_else(|| (ErrorCode::InvalidParams, format!("`{}` is not open", uri.as_str())))
    }

    fn at(&self, p: &lsp_types::TextDocumentPositionParams) -> Result<(&Document, usize), (ErrorCode, String)> {
        let doc = self.document(&p.text_document.uri)?;
        Ok((doc, doc.offset(p.position, self.encoding)))
    }

    fn capabilities(&self) -> InitializeResult {
        let encoding = match self.encoding {
            Encoding::Utf8 => PositionEncodingKind::UTF8,
            Encoding::Utf16 => PositionEncodingKind::UTF16,
        };
        InitializeResult {
            capabilities: ServerCapabilities {
                position_encoding: Some(encoding),
                text_document_sync: Some(TextDocumentSyncCapability::Options(TextDocumentSyncOptions {
                    open_close: Some(true),
                    change: Some(TextDocumentSyncKind::INCREMENTAL),
                    save: Some(TextDocumentSyncSaveOptions::Supported(true)),
                    ..TextDocumentSyncOptions::default()
                })),
                hover_provider: Some(HoverProviderCapability::Simple(true)),
                definition_provider: Some(OneOf::Left(true)),
                references_provider: Some(OneOf::Left(true)),
                rename_provider: Some(OneOf::Right(RenameOptions {
                    prepare_provider: Some(true),
                    work_done_progress_options: WorkDoneProgressOptions::default(),
                })),
                completion_provider: Some(CompletionOptions {
                    trigger_characters: Some(vec![" ".into(), "=".into(), "[".into()]),
                    ..CompletionOptions::default()
                }),
                document_formatting_provider: Some(OneOf::Left(true)),
                document_range_formatting_provider: Some(OneOf::Left(true)),
                document_symbol_provider: Some(OneOf::Left(true)),
                workspace_symbol_provider: Some(OneOf::Left(true)),
                semantic_tokens_provider: Some(lsp_types::SemanticTokensServerCapabilities::SemanticTokensOptions(
                    lsp_types::SemanticTokensOptions {
                        legend: semantic::legend(),
                        full: Some(lsp_types::SemanticTokensFullOptions::Bool(true)),
                        ..lsp_types::SemanticTokensOptions::default()
                    },
                )),
                folding_range_provider: Some(lsp_types::FoldingRangeProviderCapability::Simple(true)),
                inlay_hint_provider: Some(OneOf::Left(true)),
                code_action_provider: Some(lsp_types::CodeActionProviderCapability::Options(
                    lsp_types::CodeActionOptions {
                        code_action_kinds: Some(vec![lsp_types::CodeActionKind::QUICKFIX]),
                        ..lsp_types::CodeActionOptions::default()
                    },
                )),
                ..ServerCapabilities::default()
            },
            server_info: Some(ServerInfo { name: "fsc lsp".into(), version: Some(env!("CARGO_PKG_VERSION").into()) }),
        }
    }
}

impl Default for Server {
    fn default() -> Server {
        Server::new()
    }
}

/// UTF-8 positions when the client can take them: they need no conversion.
fn negotiate(params: &InitializeParams) -> Encoding {
    let offered = params.capabilities.general.as_ref().and_then(|g| g.position_encodings.as_ref());
    if offered.is_some_and(|e| e.contains(&PositionEncodingKind::UTF8)) {
        Encoding::Utf8
    } else {
        Encoding::Utf16
    }
}

fn parse<P: DeserializeOwned>(params: serde_json::Value) -> Result<P, (ErrorCode, String)> {
    serde_json::from_value(params).map_err(|e| (ErrorCode::InvalidParams, format!("bad parameters: {e}")))
}

fn to_value(v: impl serde::Serialize) -> Answer {
    serde_json::to_value(v).map_err(|e| (ErrorCode::InternalError, e.to_string()))
}

fn publish(uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>, version: Option<i32>) -> Notification {
    Notification::new(PublishDiagnostics::METHOD.to_string(), PublishDiagnosticsParams { uri, diagnostics, version })
}

#[cfg(test)]
mod tests {
    use super::*;
    use lsp_types::{Position, TextDocumentIdentifier, TextDocumentPositionParams};

    /// Every prefix of every golden file, as a file half typed, and every feature asked at
    /// places all through it: nothing panics (a panic would be caught, so this looks at the
    /// features directly).
    #[test]
    fn half_typed_files_never_break_a_feature() {
        let golden = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden"));
        let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(golden)
            .unwrap()
            .chain(std::fs::read_dir(golden.join("errors")).unwrap())
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "fs"))
            .collect();
        files.sort();
        assert!(files.len() > 40);
        let uri: Uri = "file:///half.fs".parse().unwrap();
        for path in files {
            let text = std::fs::read_to_string(&path).unwrap();
            let mut cut = 0;
            while cut <= text.len() {
                if text.is_char_boundary(cut) {
                    let doc = Document::new(text[..cut].to_string(), 1);
                    let _ = diagnostics::all(&uri, &doc, Encoding::Utf16);
                    let _ = semantic::tokens(&doc, Encoding::Utf16);
                    let _ = folding::ranges(&doc, Encoding::Utf16);
                    let _ = navigation::document_symbols(&doc, Encoding::Utf16);
                    let _ = formatting::format(&doc, None, Encoding::Utf16);
                    let whole = doc.range(framescript::span::Span::new(0, cut), Encoding::Utf16);
                    let _ = inlay::hints(&doc, whole, Encoding::Utf16);
                    let _ = actions::quick_fixes(&uri, &doc, whole, Encoding::Utf16);
                    for at in (0..=cut).step_by(5).filter(|&i| doc.text.is_char_boundary(i)) {
                        let _ = hover::hover(&doc, at);
                        let _ = completion::complete(&doc, at);
                        let _ = navigation::definition(&uri, &doc, at, Encoding::Utf16);
                        let _ = navigation::references(&uri, &doc, at, true, Encoding::Utf16);
                        let _ = navigation::rename(&doc, at, "renamed", Encoding::Utf16);
                    }
                }
                cut += 23;
            }
        }
        // Positions far outside the text are taken to its end.
        let mut server = Server::new();
        server.documents.insert(uri.as_str().into(), (uri.clone(), Document::new("x ako object;".into(), 1)));
        let p = TextDocumentPositionParams {
            text_document: TextDocumentIdentifier { uri },
            position: Position::new(99, 99),
        };
        assert_eq!(server.at(&p).map(|(_, o)| o).ok(), Some(13));
    }
}
