//! The HTTP side: the page (embedded in the binary), the latest frame at `/frame.json`, and
//! `/ws`, a WebSocket per page that carries frames out and commands in.

use std::future::Future;
use std::net::{Ipv4Addr, SocketAddr};
use std::sync::atomic::Ordering;

use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::http::header;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use tokio::net::TcpListener;

use super::bridge::BridgeLink;
use super::play::Command;

const INDEX_HTML: &str = include_str!("assets/index.html");
const APP_JS: &str = include_str!("assets/app.js");
const STYLE_CSS: &str = include_str!("assets/style.css");

/// Pages served at once; one more gets a message saying so and is closed.
pub const MAX_VIEWERS: usize = 8;

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum WebError {
    /// The port is taken.
    #[error(
        "port {port} on 127.0.0.1 is already in use (another `ekf-slam view` or `demo --web`?); \
         choose another with --port"
    )]
    PortInUse {
        /// The port.
        port: u16,
    },
    /// Any other failure to listen.
    #[error("cannot listen on 127.0.0.1:{port}: {source}")]
    Listen {
        /// The port.
        port: u16,
        /// The error.
        source: std::io::Error,
    },
    /// The server failed while running.
    #[error("the web server failed: {0}")]
    Serve(std::io::Error),
}

/// Listens on `127.0.0.1:port` (0 = a free port); only this machine can connect.
pub async fn bind(port: u16) -> Result<TcpListener, WebError> {
    TcpListener::bind(SocketAddr::from((Ipv4Addr::LOCALHOST, port)))
        .await
        .map_err(|source| match source.kind() {
            std::io::ErrorKind::AddrInUse => WebError::PortInUse { port },
            _ => WebError::Listen { port, source },
        })
}

/// Serves the page on `listener` until `stop` resolves.
pub async fn serve(
    listener: TcpListener,
    link: BridgeLink,
    stop: impl Future<Output = ()> + Send + 'static,
) -> Result<(), WebError> {
    let app = Router::new()
        .route("/", get(|| async { Html(INDEX_HTML) }))
        .route(
            "/app.js",
            get(|| async { asset("text/javascript", APP_JS) }),
        )
        .route("/style.css", get(|| async { asset("text/css", STYLE_CSS) }))
        .route("/frame.json", get(frame_json))
        .route("/ws", get(ws))
        .with_state(link);
    axum::serve(listener, app)
        .with_graceful_shutdown(stop)
        .await
        .map_err(WebError::Serve)
}

fn asset(content_type: &'static str, body: &'static str) -> Response {
    ([(header::CONTENT_TYPE, content_type)], body).into_response()
}

async fn frame_json(State(link): State<BridgeLink>) -> Response {
    let f = link.frames.borrow().clone();
    ([(header::CONTENT_TYPE, "application/json")], f.to_string()).into_response()
}

async fn ws(
    upgrade: WebSocketUpgrade,
    headers: axum::http::HeaderMap,
    State(link): State<BridgeLink>,
) -> Response {
    if !same_origin(&headers) {
        // A page of another site open in the same browser could otherwise drive the
        // simulator through this socket.
        return (
            axum::http::StatusCode::FORBIDDEN,
            "the lab view's socket only serves its own page",
        )
            .into_response();
    }
    upgrade.on_upgrade(move |socket| viewer(socket, link))
}

/// A browser's upgrade carries `Origin`; it must be this server (`Host`). Clients that are
/// not browsers send none and are served.
fn same_origin(headers: &axum::http::HeaderMap) -> bool {
    let Some(origin) = headers.get(header::ORIGIN) else {
        return true;
    };
    let host = headers
        .get(header::HOST)
        .and_then(|h| h.to_str().ok())
        .unwrap_or("");
    origin.to_str().ok() == Some(&format!("http://{host}"))
}

/// Counts a page while it is connected, however its socket ends.
struct ViewerSlot(std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl Drop for ViewerSlot {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::Relaxed);
    }
}

fn error_text(message: &str) -> Message {
    Message::Text(serde_json::json!({ "error": message }).to_string().into())
}

/// One page: the latest frame whenever it changes; its commands to the bridge.
async fn viewer(mut socket: WebSocket, link: BridgeLink) {
    let n = link.viewers.fetch_add(1, Ordering::Relaxed) + 1;
    let _slot = ViewerSlot(link.viewers.clone());
    if n > MAX_VIEWERS {
        let _ = socket
            .send(error_text(&format!(
                "{MAX_VIEWERS} pages are already open on this view; close one and reload"
            )))
            .await;
        let _ = socket.send(Message::Close(None)).await;
        return;
    }
    let mut frames = link.frames.clone();
    frames.mark_changed();
    loop {
        tokio::select! {
            changed = frames.changed() => {
                if changed.is_err() {
                    // The bridge has ended.
                    let _ = socket.send(error_text("the view's DDS node has stopped")).await;
                    break;
                }
                let f = frames.borrow_and_update().clone();
                if socket.send(Message::Text(f.as_ref().into())).await.is_err() {
                    break;
                }
            }
            msg = socket.recv() => match msg {
                Some(Ok(Message::Text(text))) => {
                    let reply = match Command::parse(text.as_str()) {
                        Ok(cmd) => link
                            .commands
                            .try_send(cmd)
                            .err()
                            .map(|_| "too many commands waiting; try again".to_owned()),
                        Err(e) => Some(e),
                    };
                    if let Some(e) = reply {
                        if socket.send(error_text(&e)).await.is_err() {
                            break;
                        }
                    }
                }
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => break,
                Some(Ok(_)) => {}
            }
        }
    }
}
