//! The language server (`rlscript lsp`): JSON-RPC over stdio, on `lsp-server` and
//! `lsp-types` (feature `lsp`).
//!
//! A front end over the core: `document` asks `syntax::parse` and `load_str` about each
//! open file, and every answer is made from those (hover, completion, definition, symbols,
//! code actions), `crate::format` formats. Diagnostics are published when a file is
//! opened and, debounced, once edits pause for [`DEBOUNCE`]; a request about a file with
//! edits not yet analysed analyses them first, so no answer is about old text.
//!
//! - `document.rs`: a document and its analysis, diagnostics in the protocol's terms;
//! - `position.rs`: byte offsets to and from lines and UTF-16 columns;
//! - `hover.rs`, `complete.rs`, `navigate.rs` (definition, symbols), `actions.rs` (quick fixes);
//! - `run.rs`: the command `rlscript.run`, its PASS/FAIL code lenses and snapshot fills;
//! - `vocab.rs`: the words offered and explained, the core's (`crate::vocab`) laid out as
//!   hover text, and the statements and expectation forms the core has no type for.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use lsp_server::{Connection, ExtractError, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    CodeActionRequest, CodeLensRefresh, CodeLensRequest, Completion, DocumentSymbolRequest,
    ExecuteCommand, Formatting, GotoDefinition, HoverRequest, Request as _,
};
use lsp_types::{
    CompletionOptions, GotoDefinitionResponse, Hover, HoverContents, HoverProviderCapability,
    Location, MarkupContent, MarkupKind, OneOf, PublishDiagnosticsParams, ServerCapabilities,
    TextDocumentSyncCapability, TextDocumentSyncKind, TextEdit, Uri,
};

mod actions;
mod complete;
mod document;
mod hover;
mod navigate;
mod position;
mod run;
mod vocab;

use document::Document;

/// How long edits must pause before a file's diagnostics are published.
pub const DEBOUNCE: Duration = Duration::from_millis(150);

/// Serve on stdin and stdout until the client says `exit`.
///
/// # Errors
/// A protocol error (a message that is not JSON-RPC, the connection lost before `exit`).
pub fn run_stdio() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let (connection, io_threads) = Connection::stdio();
    let capabilities = serde_json::to_value(capabilities())?;
    connection.initialize(capabilities)?;
    Server::default().serve(&connection)?;
    // The writer thread ends when the last sender is gone.
    drop(connection);
    io_threads.join()?;
    Ok(())
}

fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![" ".to_owned()]),
            ..CompletionOptions::default()
        }),
        definition_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        code_action_provider: Some(lsp_types::CodeActionProviderCapability::Simple(true)),
        code_lens_provider: Some(lsp_types::CodeLensOptions {
            resolve_provider: Some(false),
        }),
        execute_command_provider: Some(lsp_types::ExecuteCommandOptions {
            commands: vec![run::RUN.to_owned()],
            ..lsp_types::ExecuteCommandOptions::default()
        }),
        ..ServerCapabilities::default()
    }
}

/// The open documents, by URI (a `BTreeMap`: the order of anything sent is the URIs').
#[derive(Default)]
struct Server {
    documents: BTreeMap<String, Document>,
    /// Text received but not analysed yet, and when to analyse it.
    pending: BTreeMap<String, (Instant, Uri, String)>,
    /// Lens refreshes asked of the client, for their request ids.
    refreshes: u64,
}

impl Server {
    fn serve(&mut self, connection: &Connection) -> Result<(), lsp_server::ProtocolError> {
        loop {
            let next = self.pending.values().map(|(due, ..)| *due).min();
            let message = match next {
                Some(due) => {
                    let wait = due.saturating_duration_since(Instant::now());
                    match connection.receiver.recv_timeout(wait) {
                        Ok(message) => message,
                        Err(crossbeam_timeout) if crossbeam_timeout.is_timeout() => {
                            self.analyse_due(connection, Instant::now());
                            continue;
                        }
                        Err(_) => return Ok(()),
                    }
                }
                None => match connection.receiver.recv() {
                    Ok(message) => message,
                    Err(_) => return Ok(()),
                },
            };
            match message {
                Message::Request(request) => {
                    if connection.handle_shutdown(&request)? {
                        return Ok(());
                    }
                    let response = self.respond(connection, request);
                    send(connection, response.into());
                }
                Message::Notification(n) => self.notified(connection, n),
                Message::Response(_) => {}
            }
        }
    }

    fn notified(&mut self, connection: &Connection, n: Notification) {
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) =
                    n.extract::<lsp_types::DidOpenTextDocumentParams>(DidOpenTextDocument::METHOD)
                {
                    let key = p.text_document.uri.as_str().to_owned();
                    self.pending.remove(&key);
                    let doc = Document::new(p.text_document.uri, p.text_document.text);
                    publish(connection, &doc);
                    self.documents.insert(key, doc);
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) = n.extract::<lsp_types::DidChangeTextDocumentParams>(
                    DidChangeTextDocument::METHOD,
                ) {
                    // Full sync: the last change holds the whole text.
                    if let Some(change) = p.content_changes.into_iter().last() {
                        let key = p.text_document.uri.as_str().to_owned();
                        let due = Instant::now() + DEBOUNCE;
                        self.pending
                            .insert(key, (due, p.text_document.uri, change.text));
                    }
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) =
                    n.extract::<lsp_types::DidCloseTextDocumentParams>(DidCloseTextDocument::METHOD)
                {
                    let key = p.text_document.uri.as_str().to_owned();
                    self.pending.remove(&key);
                    self.documents.remove(&key);
                    let params =
                        PublishDiagnosticsParams::new(p.text_document.uri, Vec::new(), None);
                    send(
                        connection,
                        Notification::new(PublishDiagnostics::METHOD.to_owned(), params).into(),
                    );
                }
            }
            _ => {}
        }
    }

    /// Analyse the pending texts due by `now` and publish their diagnostics.
    fn analyse_due(&mut self, connection: &Connection, now: Instant) {
        let due: Vec<String> = self
            .pending
            .iter()
            .filter(|(_, (at, ..))| *at <= now)
            .map(|(key, _)| key.clone())
            .collect();
        for key in due {
            self.analyse(connection, &key);
        }
    }

    /// Analyse the pending text of `key`, if any, and publish its diagnostics.
    fn analyse(&mut self, connection: &Connection, key: &str) {
        if let Some((_, uri, text)) = self.pending.remove(key) {
            let doc = Document::new(uri, text);
            publish(connection, &doc);
            self.documents.insert(key.to_owned(), doc);
        }
    }

    fn respond(&mut self, connection: &Connection, request: Request) -> Response {
        let id = request.id.clone();
        match request.method.as_str() {
            HoverRequest::METHOD => self.with_doc::<HoverRequest>(connection, request, |doc, p| {
                let at = doc
                    .map
                    .offset(&doc.text, p.text_document_position_params.position);
                hover::hover(doc, at).map(|(span, text)| Hover {
                    contents: HoverContents::Markup(MarkupContent {
                        kind: MarkupKind::Markdown,
                        value: text,
                    }),
                    range: Some(doc.range(span)),
                })
            }),
            Completion::METHOD => self.with_doc::<Completion>(connection, request, |doc, p| {
                let at = doc.map.offset(&doc.text, p.text_document_position.position);
                Some(lsp_types::CompletionResponse::Array(complete::complete(
                    doc, at,
                )))
            }),
            GotoDefinition::METHOD => {
                self.with_doc::<GotoDefinition>(connection, request, |doc, p| {
                    let at = doc
                        .map
                        .offset(&doc.text, p.text_document_position_params.position);
                    navigate::definition(doc, at).map(|span| {
                        GotoDefinitionResponse::Scalar(Location::new(
                            doc.uri.clone(),
                            doc.range(span),
                        ))
                    })
                })
            }
            DocumentSymbolRequest::METHOD => {
                self.with_doc::<DocumentSymbolRequest>(connection, request, |doc, _| {
                    Some(lsp_types::DocumentSymbolResponse::Nested(
                        navigate::symbols(doc),
                    ))
                })
            }
            Formatting::METHOD => self.with_doc::<Formatting>(connection, request, |doc, _| {
                let formatted = crate::format::format(&doc.text).ok()?;
                let whole = doc.range(crate::ast::Span::new(0, doc.text.len()));
                Some(if formatted == doc.text {
                    Vec::new()
                } else {
                    vec![TextEdit::new(whole, formatted)]
                })
            }),
            CodeActionRequest::METHOD => {
                self.with_doc::<CodeActionRequest>(connection, request, |doc, p| {
                    Some(actions::quick_fixes(doc, p.range))
                })
            }
            CodeLensRequest::METHOD => {
                self.with_doc::<CodeLensRequest>(connection, request, |doc, _| {
                    Some(run::lenses(doc, doc.outcomes.as_ref()))
                })
            }
            ExecuteCommand::METHOD => self.execute(connection, request),
            _ => Response::new_err(
                id,
                lsp_server::ErrorCode::MethodNotFound as i32,
                format!("unknown method `{}`", request.method),
            ),
        }
    }

    /// `rlscript.run URI`: train and judge the document's expectations (this blocks the
    /// server while it trains), then ask the client to redraw its lenses.
    fn execute(&mut self, connection: &Connection, request: Request) -> Response {
        let id = request.id.clone();
        let params =
            match request.extract::<lsp_types::ExecuteCommandParams>(ExecuteCommand::METHOD) {
                Ok((_, params)) => params,
                Err(e) => {
                    return Response::new_err(
                        id,
                        lsp_server::ErrorCode::InvalidParams as i32,
                        e.to_string(),
                    );
                }
            };
        let key = params
            .arguments
            .first()
            .and_then(|a| a.as_str())
            .map(str::to_owned);
        let (true, Some(key)) = (params.command == run::RUN, key) else {
            return Response::new_err(
                id,
                lsp_server::ErrorCode::InvalidParams as i32,
                format!("unknown command `{}` or no document", params.command),
            );
        };
        self.analyse(connection, &key);
        let Some(doc) = self.documents.get_mut(&key) else {
            return Response::new_ok(id, serde_json::Value::Null);
        };
        doc.outcomes = run::run(doc);
        self.refreshes += 1;
        let refresh = Request::new(
            RequestId::from(format!("rlscript-refresh-{}", self.refreshes)),
            CodeLensRefresh::METHOD.to_owned(),
            serde_json::Value::Null,
        );
        send(connection, refresh.into());
        Response::new_ok(id, serde_json::Value::Null)
    }

    /// Answer a request about one document with `f`: `null` when the document is not open.
    fn with_doc<R>(
        &mut self,
        connection: &Connection,
        request: Request,
        f: impl FnOnce(&Document, R::Params) -> R::Result,
    ) -> Response
    where
        R: lsp_types::request::Request,
        R::Params: HasUri,
    {
        let id: RequestId = request.id.clone();
        let params = match request.extract::<R::Params>(R::METHOD) {
            Ok((_, params)) => params,
            Err(ExtractError::JsonError { error, .. }) => {
                return Response::new_err(
                    id,
                    lsp_server::ErrorCode::InvalidParams as i32,
                    error.to_string(),
                );
            }
            Err(ExtractError::MethodMismatch(_)) => {
                return Response::new_err(
                    id,
                    lsp_server::ErrorCode::InternalError as i32,
                    "method mismatch".to_owned(),
                );
            }
        };
        let key = params.uri().as_str().to_owned();
        self.analyse(connection, &key);
        match self.documents.get(&key) {
            Some(doc) => Response::new_ok(id, f(doc, params)),
            None => Response::new_ok(id, serde_json::Value::Null),
        }
    }
}

/// The document a request is about.
trait HasUri {
    fn uri(&self) -> &Uri;
}

impl HasUri for lsp_types::HoverParams {
    fn uri(&self) -> &Uri {
        &self.text_document_position_params.text_document.uri
    }
}

impl HasUri for lsp_types::CompletionParams {
    fn uri(&self) -> &Uri {
        &self.text_document_position.text_document.uri
    }
}

impl HasUri for lsp_types::GotoDefinitionParams {
    fn uri(&self) -> &Uri {
        &self.text_document_position_params.text_document.uri
    }
}

impl HasUri for lsp_types::DocumentSymbolParams {
    fn uri(&self) -> &Uri {
        &self.text_document.uri
    }
}

impl HasUri for lsp_types::DocumentFormattingParams {
    fn uri(&self) -> &Uri {
        &self.text_document.uri
    }
}

impl HasUri for lsp_types::CodeLensParams {
    fn uri(&self) -> &Uri {
        &self.text_document.uri
    }
}

impl HasUri for lsp_types::CodeActionParams {
    fn uri(&self) -> &Uri {
        &self.text_document.uri
    }
}

fn publish(connection: &Connection, doc: &Document) {
    let params = PublishDiagnosticsParams::new(doc.uri.clone(), doc.lsp_diagnostics(), None);
    send(
        connection,
        Notification::new(PublishDiagnostics::METHOD.to_owned(), params).into(),
    );
}

/// Send a message; a client gone away is noticed by the receiving side, which then stops.
fn send(connection: &Connection, message: Message) {
    let _ = connection.sender.send(message);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every question at every offset of every corpus file and scenario, valid or not, is
    /// answered without a panic, and every range sent lies within the text.
    #[test]
    fn every_answer_at_every_offset_of_the_corpus() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut checked = 0;
        for dir in ["tests/corpus", "scenarios"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                let Ok(text) = std::fs::read_to_string(&path) else {
                    continue;
                };
                let uri: Uri = "file:///corpus/file.rlgrid".parse().unwrap();
                let doc = Document::new(uri, text);
                let end = doc.map.position(&doc.text, doc.text.len());
                let within = |r: lsp_types::Range| r.start <= r.end && r.end <= end;
                assert!(doc.lsp_diagnostics().iter().all(|d| within(d.range)));
                assert!(navigate::symbols(&doc).iter().all(|s| within(s.range)));
                // Each offset costs a walk of the lines above it: the few long files are left out.
                if doc.text.len() > 4_000 {
                    continue;
                }
                for at in (0..=doc.text.len()).filter(|&i| doc.text.is_char_boundary(i)) {
                    if let Some((span, _)) = hover::hover(&doc, at) {
                        assert!(within(doc.range(span)), "{}: {at}", path.display());
                    }
                    let _ = complete::complete(&doc, at);
                    let _ = navigate::definition(&doc, at);
                    // Between the `\r` and `\n` of a line end is the same place as before it.
                    let inside_crlf =
                        doc.text[..at].ends_with('\r') && doc.text[at..].starts_with('\n');
                    let position = doc.map.position(&doc.text, at);
                    if !inside_crlf {
                        assert_eq!(
                            doc.map.offset(&doc.text, position),
                            at,
                            "{}",
                            path.display()
                        );
                    }
                }
                checked += 1;
            }
        }
        assert!(checked > 150, "{checked}");
    }
}
