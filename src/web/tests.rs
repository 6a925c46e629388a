//! The web server against a stand-in bridge: no DDS, only TCP on 127.0.0.1.

use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

use futures::{SinkExt, StreamExt};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::Message;

use super::bridge::{link, BridgeEnds};
use super::play::Command;
use super::server::{self, WebError, MAX_VIEWERS};

async fn start() -> (u16, BridgeEnds, tokio::sync::oneshot::Sender<()>) {
    let listener = server::bind(0).await.unwrap();
    let port = listener.local_addr().unwrap().port();
    let (l, ends) = link();
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    tokio::spawn(server::serve(listener, l, async move {
        let _ = rx.await;
    }));
    (port, ends, tx)
}

async fn get(port: u16, path: &str) -> String {
    let mut s = tokio::net::TcpStream::connect(("127.0.0.1", port))
        .await
        .unwrap();
    s.write_all(format!("GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").as_bytes())
        .await
        .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).await.unwrap();
    out
}

async fn next_text<S>(ws: &mut S) -> String
where
    S: futures::Stream<Item = Result<Message, tokio_tungstenite::tungstenite::Error>> + Unpin,
{
    loop {
        let m = tokio::time::timeout(Duration::from_secs(5), ws.next())
            .await
            .expect("a message in time")
            .expect("socket open")
            .expect("no socket error");
        if let Message::Text(t) = m {
            return t.to_string();
        }
    }
}

#[tokio::test]
async fn a_taken_port_is_a_clear_error() {
    let listener = server::bind(0).await.unwrap();
    let port = listener.local_addr().unwrap().port();
    let e = server::bind(port).await.unwrap_err();
    assert!(matches!(e, WebError::PortInUse { port: p } if p == port));
    let text = e.to_string();
    assert!(
        text.contains("already in use") && text.contains("--port"),
        "{text}"
    );
}

#[tokio::test]
async fn the_page_and_its_assets_are_served_from_the_binary() {
    let (port, _ends, _stop) = start().await;
    let index = get(port, "/").await;
    assert!(index.starts_with("HTTP/1.1 200"), "{index}");
    assert!(index.contains("<canvas") && index.contains("app.js"));
    let js = get(port, "/app.js").await;
    assert!(js.contains("text/javascript") && js.contains("WebSocket"));
    assert!(get(port, "/style.css").await.contains("text/css"));
    assert!(get(port, "/nothing").await.starts_with("HTTP/1.1 404"));
}

#[tokio::test]
async fn frames_go_to_every_page_and_commands_come_back() {
    let (port, mut ends, _stop) = start().await;
    let url = format!("ws://127.0.0.1:{port}/ws");
    let (mut a, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    let (mut b, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    // Both get the current frame at once, then every new one.
    assert_eq!(next_text(&mut a).await, "{}");
    assert_eq!(next_text(&mut b).await, "{}");
    ends.frames.send_replace(Arc::from(r#"{"seq":1}"#));
    assert_eq!(next_text(&mut a).await, r#"{"seq":1}"#);
    assert_eq!(next_text(&mut b).await, r#"{"seq":1}"#);
    assert!(get(port, "/frame.json").await.ends_with(r#"{"seq":1}"#));
    assert_eq!(ends.viewers.load(Ordering::Relaxed), 2);

    // A command from either page reaches the bridge; a bad one gets an answer saying why.
    b.send(Message::Text(r#"{"cmd":"step"}"#.into()))
        .await
        .unwrap();
    let cmd = tokio::time::timeout(Duration::from_secs(5), ends.commands.recv()).await;
    assert_eq!(cmd.unwrap(), Some(Command::Step));
    a.send(Message::Text(r#"{"cmd":"fly"}"#.into()))
        .await
        .unwrap();
    let reply: serde_json::Value = serde_json::from_str(&next_text(&mut a).await).unwrap();
    assert!(reply["error"].as_str().unwrap().contains("unknown command"));

    // A page that goes away frees its slot; the other keeps its frames.
    drop(a);
    for _ in 0..100 {
        if ends.viewers.load(Ordering::Relaxed) == 1 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert_eq!(ends.viewers.load(Ordering::Relaxed), 1);
    ends.frames.send_replace(Arc::from(r#"{"seq":2}"#));
    assert_eq!(next_text(&mut b).await, r#"{"seq":2}"#);
}

#[tokio::test]
async fn a_page_beyond_the_limit_is_told_so() {
    let (port, ends, _stop) = start().await;
    let url = format!("ws://127.0.0.1:{port}/ws");
    let mut open = Vec::new();
    for _ in 0..MAX_VIEWERS {
        let (mut s, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
        next_text(&mut s).await;
        open.push(s);
    }
    let (mut extra, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    let reply: serde_json::Value = serde_json::from_str(&next_text(&mut extra).await).unwrap();
    assert!(reply["error"].as_str().unwrap().contains("already open"));
    drop(open);
    drop(ends);
}

#[tokio::test]
async fn a_socket_opened_by_another_sites_page_is_refused() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let (port, _ends, _stop) = start().await;
    let url = format!("ws://127.0.0.1:{port}/ws");
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut()
        .insert("Origin", "http://example.com".parse().unwrap());
    assert!(tokio_tungstenite::connect_async(req).await.is_err());
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut().insert(
        "Origin",
        format!("http://127.0.0.1:{port}").parse().unwrap(),
    );
    let (mut own, _) = tokio_tungstenite::connect_async(req).await.unwrap();
    assert_eq!(next_text(&mut own).await, "{}");
}

#[test]
fn default_topics_follow_the_namespace() {
    let t = super::Topics::in_namespace("/");
    assert_eq!(t.state, "/slam/state");
    assert_eq!(t.truth_landmarks, "/ground_truth/landmarks");
    let t = super::Topics::in_namespace("/robot2/");
    assert_eq!(t.pose, "/robot2/slam/pose");
}

#[tokio::test]
async fn a_seed_from_a_page_reaches_the_bridge_and_a_bad_one_is_answered() {
    let (port, mut ends, _stop) = start().await;
    let url = format!("ws://127.0.0.1:{port}/ws");
    let (mut a, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    assert_eq!(next_text(&mut a).await, "{}");
    for bad in [
        r#"{"cmd":"restart","seed":"x1"}"#,
        r#"{"cmd":"restart","seed":"18446744073709551616"}"#,
        r#"{"cmd":"restart"}"#,
    ] {
        a.send(Message::Text(bad.into())).await.unwrap();
        let reply: serde_json::Value = serde_json::from_str(&next_text(&mut a).await).unwrap();
        let e = reply["error"].as_str().unwrap();
        assert!(e.contains("0 to 9223372036854775807"), "{bad}: {e}");
    }
    a.send(Message::Text(r#"{"cmd":"restart","seed":"31"}"#.into()))
        .await
        .unwrap();
    let cmd = tokio::time::timeout(Duration::from_secs(5), ends.commands.recv()).await;
    assert_eq!(cmd.unwrap(), Some(Command::Restart { seed: 31 }));
    // Nothing bad went through before it.
    assert!(ends.commands.try_recv().is_err());
}
