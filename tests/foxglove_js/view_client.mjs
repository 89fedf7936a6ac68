// An independent client of the live view: the official @foxglove/ws-protocol client, the messages
// decoded from the channels' own ros2msg schemas (@foxglove/rosmsg, @foxglove/rosmsg2-serialization).
//
// Usage: node view_client.mjs ws://127.0.0.1:<port>
// It subscribes to every channel the server advertises and keeps what a viewer would show: the
// live markers of each MarkerArray topic (ADD/MODIFY, DELETE, DELETEALL of a namespace or, with
// namespace "", of everything on that topic), the newest transform of each child frame from
// tf2_msgs/msg/TFMessage topics, the last String of each std_msgs/msg/String topic, the last
// /clock and the server's time. It prints one JSON line per event ({"event": "open"}, and
// {"event": "advertised", "topics": [...]} for each advertisement, whose channels it then
// subscribes), and a {"event": "report", ...} line for every line "report" read on stdin; "quit"
// or the end of its input ends it.

import { createRequire } from "node:module";
import readline from "node:readline";

// The packages are CommonJS: required, not imported by name.
const require = createRequire(import.meta.url);
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const WebSocket = require("ws");

const ADD = 0, MODIFY = 1, DELETE = 2, DELETEALL = 3;
const url = process.argv[2];
// The current Foxglove app offers both names; the SDK's server (like foxglove_bridge 3.x) takes only
// the newer one, the protocol being the same (offered alone, the library's own name gets HTTP 400).
const ws = new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });

let serverInfo = null;
let serverTime = null;
let clock = null;
const channels = new Map(); // channel id -> {topic, schemaName, reader}
const subscriptions = new Map(); // subscription id -> channel
const counts = {}; // topic -> messages received
const markers = {}; // topic -> Map("ns\u0000id" -> {ns, id, text})
const transforms = {}; // topic -> {child: {parent, stamp}}
const strings = {}; // topic -> last data
const errors = [];

function emit(obj) {
  process.stdout.write(JSON.stringify(obj, (_, v) => (typeof v === "bigint" ? v.toString() : v)) + "\n");
}

function nanoseconds(time) {
  return BigInt(time.sec) * 1000000000n + BigInt(time.nanosec);
}

function applyMarkers(topic, msg) {
  const live = (markers[topic] ??= new Map());
  for (const m of msg.markers) {
    const key = `${m.ns}\u0000${m.id}`;
    if (m.action === DELETEALL) {
      for (const [k, v] of live) {
        if (m.ns === "" || v.ns === m.ns) live.delete(k);
      }
    } else if (m.action === DELETE) {
      live.delete(key);
    } else if (m.action === ADD || m.action === MODIFY) {
      live.set(key, { ns: m.ns, id: m.id, text: m.text });
    }
  }
}

function onMessage(channel, data) {
  const msg = channel.reader.readMessage(data);
  counts[channel.topic] = (counts[channel.topic] ?? 0) + 1;
  switch (channel.schemaName) {
    case "visualization_msgs/msg/MarkerArray":
      applyMarkers(channel.topic, msg);
      break;
    case "tf2_msgs/msg/TFMessage": {
      const tree = (transforms[channel.topic] ??= {});
      for (const t of msg.transforms) {
        tree[t.child_frame_id] = { parent: t.header.frame_id, stamp: nanoseconds(t.header.stamp) };
      }
      break;
    }
    case "std_msgs/msg/String":
      strings[channel.topic] = msg.data;
      break;
    case "rosgraph_msgs/msg/Clock":
      clock = nanoseconds(msg.clock);
      break;
  }
}

client.on("serverInfo", (info) => {
  serverInfo = info;
});
client.on("time", ({ timestamp }) => {
  serverTime = timestamp;
});
client.on("advertise", (advertised) => {
  for (const c of advertised) {
    if (c.encoding !== "cdr" || c.schemaEncoding !== "ros2msg") continue;
    try {
      const reader = new MessageReader(parse(c.schema, { ros2: true }));
      const channel = { topic: c.topic, schemaName: c.schemaName, reader };
      channels.set(c.id, channel);
      subscriptions.set(client.subscribe(c.id), channel);
    } catch (error) {
      errors.push(`${c.topic}: ${error}`);
    }
  }
  emit({ event: "advertised", topics: advertised.map((c) => c.topic) });
});
client.on("message", ({ subscriptionId, data }) => {
  const channel = subscriptions.get(subscriptionId);
  if (channel === undefined) return;
  try {
    onMessage(channel, new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  } catch (error) {
    errors.push(`${channel.topic}: ${error}`);
  }
});
client.on("error", (error) => {
  errors.push(`websocket: ${error?.message ?? error}`);
});
client.on("close", (event) => {
  emit({ event: "closed", code: event?.code, reason: String(event?.reason ?? ""), errors });
  process.exit(0);
});
client.on("open", () => {
  emit({ event: "open" });
});

function report() {
  const live = {};
  for (const [topic, map] of Object.entries(markers)) live[topic] = [...map.values()];
  emit({
    event: "report",
    subprotocol: ws.protocol,
    capabilities: serverInfo?.capabilities ?? null,
    serverTime,
    clock,
    topics: [...channels.values()].map((c) => c.topic),
    counts,
    markers: live,
    transforms,
    strings,
    errors,
  });
}

readline.createInterface({ input: process.stdin }).on("line", (line) => {
  if (line.trim() === "report") report();
  else if (line.trim() === "quit") client.close();
}).on("close", () => client.close());
