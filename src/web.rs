//! The lab page, live in a browser: `ekf-slam demo --web` and `ekf-slam view`.
//!
//! | module | what | DDS? |
//! |---|---|---|
//! | [`frame`] | the JSON [`frame::Frame`] the page draws, and [`frame::ViewModel`], which builds it from messages | no |
//! | [`play`] | the page's commands, and the pacing of "play" through the simulator's `~/step` | no |
//! | [`bridge`] | the view's DDS node: subscriptions, the simulator's services, frames out | yes |
//! | [`server`] | HTTP on 127.0.0.1 (axum): the embedded page, `/frame.json`, `/ws` | no |
//!
//! The page (`src/web/assets/`: one HTML file, plain JavaScript drawing on a canvas, CSS) is
//! compiled into the binary, so the view works without network access or files next to
//! the binary. Several pages may be open at once (up to [`server::MAX_VIEWERS`]); they
//! see the same frames and any of them can drive the controls.

pub mod bridge;
pub mod frame;
pub mod play;
pub mod server;

use std::sync::Arc;

use anyhow::Context as _;
use ros_runtime::{ContextSettings, NodeIdentity};
use tokio::sync::watch;
use tokio::task::JoinHandle;

use bridge::{BridgeConfig, BridgeEnds, Topics};

/// The port when `--port` is not given.
pub const DEFAULT_PORT: u16 = 8080;

/// `ekf-slam view` arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// Port on 127.0.0.1 (0 = any free port, printed at start).
    #[arg(long, default_value_t = DEFAULT_PORT)]
    pub port: u16,
    /// DDS domain [default: ROS_DOMAIN_ID, else 0, as the nodes].
    #[arg(long)]
    pub domain: Option<u16>,
    /// Namespace of the nodes to view (`/robot1`): its `slam/*`, `evaluation`, `odom`,
    /// `landmark_detections` and `ground_truth/*`.
    #[arg(long, default_value = "/")]
    pub namespace: String,
    /// The simulator node whose `~/pause`, `~/resume` and `~/step` the controls call; the
    /// controls stay hidden until its services are found.
    #[arg(long, default_value = "/sim_node")]
    pub sim_node: String,
}

/// A running view: its address and how to stop it.
pub struct WebView {
    /// `http://127.0.0.1:PORT/`.
    pub url: String,
    settings: ContextSettings,
    stop: watch::Sender<bool>,
    server: JoinHandle<Result<(), server::WebError>>,
    bridge: RunningBridge,
}

/// The view's DDS node, running; it hands its ends back when it stops.
struct RunningBridge {
    stop: watch::Sender<bool>,
    task: JoinHandle<(BridgeEnds, Result<(), ros_runtime::RuntimeError>)>,
}

async fn until(mut rx: watch::Receiver<bool>) {
    let _ = rx.wait_for(|v| *v).await;
}

impl RunningBridge {
    fn start(
        settings: &ContextSettings,
        cfg: BridgeConfig,
        mut ends: BridgeEnds,
    ) -> anyhow::Result<RunningBridge> {
        let context = ros_runtime::make_context(settings)?;
        let identity = NodeIdentity::new("web_view", "/")?;
        let (stop, stop_rx) = watch::channel(false);
        let task = tokio::spawn(async move {
            let r = bridge::run_bridge(&context, identity, cfg, &mut ends, until(stop_rx)).await;
            drop(context);
            (ends, r)
        });
        Ok(RunningBridge { stop, task })
    }

    async fn stop(self) -> anyhow::Result<(BridgeEnds, Result<(), ros_runtime::RuntimeError>)> {
        let _ = self.stop.send(true);
        self.task.await.context("the view's DDS node")
    }
}

impl WebView {
    /// Listens on `port` and starts the view's DDS node on `settings`; fails at once (before
    /// anything else starts) when the port is taken.
    pub async fn start(
        port: u16,
        settings: ContextSettings,
        cfg: BridgeConfig,
    ) -> anyhow::Result<WebView> {
        let listener = server::bind(port).await?;
        let addr = listener.local_addr().context("the web server's address")?;
        let (link, ends) = bridge::link();
        let (stop, stop_rx) = watch::channel(false);
        let bridge = RunningBridge::start(&settings, cfg, ends)?;
        let server = tokio::spawn(server::serve(listener, link, until(stop_rx)));
        Ok(WebView {
            url: format!("http://{addr}/"),
            settings,
            stop,
            server,
            bridge,
        })
    }

    /// Replaces the view's DDS node by a fresh one on `cfg` (the demo's next run); the pages
    /// stay connected. A new node, rather than a reset model, so that no sample of the
    /// previous run that is still queued in a subscription can reach the new run's frames.
    pub async fn restart_bridge(self, cfg: BridgeConfig) -> anyhow::Result<WebView> {
        let WebView {
            url,
            settings,
            stop,
            server,
            bridge,
        } = self;
        let (ends, result) = bridge.stop().await?;
        if let Err(e) = result {
            log::warn!("view: the previous run's DDS node ended with an error: {e}");
        }
        let bridge = RunningBridge::start(&settings, cfg, ends)?;
        Ok(WebView {
            url,
            settings,
            stop,
            server,
            bridge,
        })
    }

    /// Stops the server and the DDS node.
    pub async fn stop(self) -> anyhow::Result<()> {
        let _ = self.stop.send(true);
        let (_, bridge) = self.bridge.stop().await?;
        let server = self.server.await.context("the web server task")?;
        server?;
        bridge?;
        Ok(())
    }
}

/// Counts SIGINT/SIGTERM, so that one program can wait for "the next" signal more than
/// once (the demo with `--web` ends its run on the first and its view on the next).
pub fn signal_counter() -> anyhow::Result<watch::Receiver<u32>> {
    let mut signals = ros_runtime::ShutdownSignal::install()?;
    let (tx, rx) = watch::channel(0u32);
    let tx = Arc::new(tx);
    tokio::spawn(async move {
        loop {
            signals.wait().await;
            tx.send_modify(|n| *n += 1);
        }
    });
    Ok(rx)
}

/// Resolves once the counter has passed `seen`.
pub async fn signal_after(mut rx: watch::Receiver<u32>, seen: u32) {
    let _ = rx.wait_for(|n| *n > seen).await;
}

/// `ekf-slam view [--port P] [--domain D] [--namespace NS] [--sim-node NAME]`.
pub fn main(args: ViewArgs) -> anyhow::Result<()> {
    ros_runtime::logging::init_logging(Some(ros_runtime::LogLevel::Warn));
    let mut settings = ContextSettings::from_env()?;
    if let Some(d) = args.domain {
        if d > ros_runtime::context::MAX_DOMAIN_ID {
            anyhow::bail!(
                "--domain {d}: ROS 2 domain IDs are 0..={}",
                ros_runtime::context::MAX_DOMAIN_ID
            );
        }
        settings.domain_id = d;
    }
    if !args.namespace.starts_with('/') {
        anyhow::bail!(
            "--namespace {:?}: give an absolute namespace such as /robot1",
            args.namespace
        );
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    runtime.block_on(async {
        let signals = signal_counter()?;
        let cfg = BridgeConfig {
            topics: Topics::in_namespace(&args.namespace),
            sim_node: args.sim_node.clone(),
            dt_s: None,
            total_steps: None,
            sensor_range_m: None,
            start_paused: None,
            run: None,
            source: format!(
                "attached to {} on domain {}{}",
                args.namespace,
                settings.domain_id,
                if settings.localhost_only {
                    " (loopback only)"
                } else {
                    ""
                }
            ),
        };
        let domain_id = settings.domain_id;
        let view = WebView::start(args.port, settings, cfg).await?;
        eprintln!(
            "ekf-slam view: {} on domain {} — open {} (Ctrl-C ends)",
            args.namespace, domain_id, view.url
        );
        signal_after(signals, 0).await;
        view.stop().await
    })
}

#[cfg(test)]
mod tests;
