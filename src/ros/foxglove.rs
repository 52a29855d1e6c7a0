//! Foxglove live (`foxglove.enabled`): the node's output topics served over the Foxglove WebSocket
//! protocol by the official SDK (`foxglove` crate), so a machine without ROS watches the fluid in
//! the Foxglove app. Thin glue, like the recorder: nothing here touches the world.
//!
//! - One raw channel per output topic, named as on DDS, with message encoding `cdr` and the
//!   topic's `ros2msg` schema ([`crate::bag::schema`], the bags' texts). A payload is
//!   [`super::msgs::to_cdr`] of the message the node publishes: the serializer RustDDS uses for
//!   the wire, so the bytes are the DDS and bag bytes. The log time is the simulated time, as in
//!   the bags.
//! - Nothing is serialized for a topic no client subscribes to (`RawChannel::has_sinks`); with
//!   `foxglove.enabled` false there is no server and no channel at all.
//! - No call from the simulation blocks: the SDK puts each message into a bounded per-client
//!   queue with `try_send`, dropping the oldest queued message when it is full, and a task of its
//!   own runtime writes to the socket. A client that reads too slowly (or stopped reading) loses
//!   its oldest messages; the first drop is one warning on stderr. A client that vanished is
//!   removed by the SDK when its socket closes.
//! - `/tf_static` and `/robot_description` are transient local on DDS: the last message of each
//!   is kept and sent to each client as it subscribes, so late clients get them too.

use super::record::RecTopic;
use crate::bag::schema::msgdef;
use anyhow::{anyhow, Context as _};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, PartialMetadata, RawChannel, Schema, WebSocketServerHandle};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Messages queued per client before the oldest is dropped. The SDK bounds its queue by count, not
/// bytes: at 100k particles a cloud is 3.2 MB, so a stalled client pins at most this many
/// messages (mostly small ones: /clock and the wrenches go out every step).
pub const CLIENT_QUEUE: usize = 128;

/// Said once per process, on the first message the SDK drops for a slow client.
static WARNED_SLOW_CLIENT: AtomicBool = AtomicBool::new(false);

/// A transient-local topic's channel and its last message (CDR bytes, log time in ns).
struct Latched {
    channel: Arc<RawChannel>,
    last: Option<(Vec<u8>, u64)>,
}

/// The transient-local topics by channel, shared with the server's listener.
type LatchedMap = Arc<Mutex<BTreeMap<u64, Latched>>>;

/// The running server and its channels.
pub struct Foxglove {
    context: Arc<Context>,
    handle: Option<WebSocketServerHandle>,
    runtime: Option<tokio::runtime::Runtime>,
    channels: BTreeMap<String, Arc<RawChannel>>,
    latched: LatchedMap,
    /// Time spent in [`Foxglove::publish`] since the last [`Foxglove::take_busy`].
    busy: Duration,
}

/// Sends a transient-local topic's last message to a client as it subscribes.
struct Listener {
    latched: LatchedMap,
}

impl ServerListener for Listener {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        // The SDK calls this with no lock of its own held, after the subscription is in place.
        let map = self.latched.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(Latched {
            channel,
            last: Some((bytes, log_time)),
        }) = map.get(&u64::from(channel.id()))
        {
            channel.log_with_meta_to_sink(
                bytes,
                PartialMetadata {
                    log_time: Some(*log_time),
                },
                client.sink_id(),
            );
        }
    }

    fn on_client_connect(&self) {
        eprintln!("fluid_node: a Foxglove client connected");
    }

    fn on_client_disconnect(&self) {
        eprintln!("fluid_node: a Foxglove client disconnected");
    }
}

impl Foxglove {
    /// Binds the server on `address:port` (port 0: any free port) on a runtime of its own, one
    /// worker thread beside the simulation's. Done before the node joins the DDS graph, so a
    /// taken port fails fast.
    pub fn start(address: &str, port: u16) -> anyhow::Result<Foxglove> {
        forward_sdk_log();
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("foxglove")
            .enable_all()
            .build()
            .context("starting the Foxglove runtime")?;
        let context = Context::new();
        let latched: LatchedMap = Arc::default();
        let server = foxglove::WebSocketServer::new()
            .name("fluid_node")
            .bind(address, port)
            .context(&context)
            .message_backlog_size(CLIENT_QUEUE)
            .listener(Arc::new(Listener {
                latched: Arc::clone(&latched),
            }));
        // Started from inside the runtime, the server spawns its tasks there.
        let handle = runtime
            .block_on(server.start())
            .map_err(|e| anyhow!("serving Foxglove on {address}:{port}: {e}"))?;
        Ok(Foxglove {
            context,
            handle: Some(handle),
            runtime: Some(runtime),
            channels: BTreeMap::new(),
            latched,
            busy: Duration::ZERO,
        })
    }

    /// The port the server listens on.
    pub fn port(&self) -> u16 {
        self.handle.as_ref().map_or(0, |h| h.port())
    }

    /// A channel for each output topic, with its `ros2msg` schema.
    pub fn register(&mut self, topics: &[RecTopic]) -> anyhow::Result<()> {
        for t in topics.iter().filter(|t| t.output) {
            let text = msgdef(&t.type_name)
                .ok_or_else(|| anyhow!("no ros2msg schema for {}", t.type_name))?;
            let channel = self
                .context
                .channel_builder(t.name.as_str())
                .message_encoding("cdr")
                .schema(Schema::new(
                    t.type_name.as_str(),
                    "ros2msg",
                    text.into_bytes(),
                ))
                .build_raw()
                .map_err(|e| anyhow!("Foxglove channel {}: {e}", t.name))?;
            if t.transient_local {
                self.latched
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .insert(
                        u64::from(channel.id()),
                        Latched {
                            channel: Arc::clone(&channel),
                            last: None,
                        },
                    );
            }
            self.channels.insert(t.name.clone(), channel);
        }
        Ok(())
    }

    /// Sends `m` on `topic` at simulated time `t` (s) to the clients subscribed to it. Serializes
    /// only when one is (or the topic is transient local, kept for later clients). Never blocks.
    pub fn publish<M: Serialize>(&mut self, topic: &str, t: f64, m: &M) {
        let start = Instant::now();
        if let Some(channel) = self.channels.get(topic) {
            let mut latched = self.latched.lock().unwrap_or_else(|e| e.into_inner());
            let keep = latched.get_mut(&u64::from(channel.id()));
            if channel.has_sinks() || keep.is_some() {
                let bytes = super::msgs::to_cdr(m);
                let log_time = super::msgs::Time::from_secs(t).as_nanos();
                channel.log_with_meta(
                    &bytes,
                    PartialMetadata {
                        log_time: Some(log_time),
                    },
                );
                if let Some(k) = keep {
                    k.last = Some((bytes, log_time));
                }
            }
        }
        self.busy += start.elapsed();
    }

    /// The time spent publishing since the last call.
    pub fn take_busy(&mut self) -> Duration {
        std::mem::take(&mut self.busy)
    }

    /// Stops the server without waiting on its clients: a client that stopped reading must not
    /// hold the node's exit.
    pub fn shutdown(mut self) {
        if let Some(h) = self.handle.take() {
            drop(h.stop());
        }
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(Duration::from_millis(200));
        }
    }
}

/// The SDK reports through `tracing`: its warnings and errors become the node's stderr lines, at
/// most one a second (a vanished client makes one per message sent to it until the SDK notices),
/// and its note that a client's queue was full becomes the one slow-client warning.
fn forward_sdk_log() {
    let _ = tracing::subscriber::set_global_default(SdkLog {
        last: Mutex::new((None, 0)),
    });
}

struct SdkLog {
    /// When the last line was forwarded, and how many were held back since.
    last: Mutex<(Option<Instant>, u64)>,
}

/// A `tracing` event's message text.
struct Message(String);

impl tracing::field::Visit for Message {
    fn record_debug(&mut self, field: &tracing::field::Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            self.0 = format!("{value:?}");
        }
    }

    fn record_str(&mut self, field: &tracing::field::Field, value: &str) {
        if field.name() == "message" {
            self.0 = value.to_string();
        }
    }
}

impl tracing::Subscriber for SdkLog {
    fn enabled(&self, m: &tracing::Metadata<'_>) -> bool {
        m.target().starts_with("foxglove") && *m.level() <= tracing::Level::INFO
    }

    fn new_span(&self, _: &tracing::span::Attributes<'_>) -> tracing::span::Id {
        tracing::span::Id::from_u64(1)
    }

    fn record(&self, _: &tracing::span::Id, _: &tracing::span::Record<'_>) {}

    fn record_follows_from(&self, _: &tracing::span::Id, _: &tracing::span::Id) {}

    fn event(&self, e: &tracing::Event<'_>) {
        let mut m = Message(String::new());
        e.record(&mut m);
        let level = *e.metadata().level();
        if m.0.starts_with("outbox for client") {
            if !WARNED_SLOW_CLIENT.swap(true, Ordering::Relaxed) {
                eprintln!(
                    "fluid_node: warning: a Foxglove client reads slower than the node publishes: \
                     its oldest queued messages are dropped (at most {CLIENT_QUEUE} queued per \
                     client); the simulation goes on. Said once."
                );
            }
        } else if level <= tracing::Level::WARN {
            let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
            if last.0.is_some_and(|t| t.elapsed() < Duration::from_secs(1)) {
                last.1 += 1;
                return;
            }
            let held = match std::mem::take(&mut last.1) {
                0 => String::new(),
                n => format!(" ({n} more held back before this one)"),
            };
            *last = (Some(Instant::now()), 0);
            eprintln!(
                "fluid_node: foxglove: {}: {}{held}",
                level.as_str().to_lowercase(),
                m.0
            );
        }
    }

    fn enter(&self, _: &tracing::span::Id) {}

    fn exit(&self, _: &tracing::span::Id) {}
}
