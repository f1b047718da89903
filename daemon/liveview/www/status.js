// doa-slamd status page: a small Foxglove WebSocket client (subprotocol foxglove.websocket.v1)
// that draws the map (foxglove.Grid), the scan (foxglove.LaserScan), the particles
// (foxglove.PosesInFrame) and the pose (foxglove.PoseInFrame), plots the factor a
// (doa.DegeneracyFactor) and shows the health line (foxglove.Log). window.doaStatus holds what
// was drawn, for tests and the curious.
"use strict";

const state = {
  connected: false, messages: 0, map: null, mapKnownCells: 0, scanPoints: 0, particles: 0,
  pose: null, factors: [], health: "", errors: [],
};
window.doaStatus = state;

const topicsWanted = ["/map", "/pose", "/scan", "/particles", "/doa/factor", "/status"];
const channelsById = new Map();   // channel id -> topic
const topicBySubscription = new Map();
let mapImage = null;              // ImageBitmap-like canvas of the grid
let grid = null;                  // {originX, originY, cell, width, height}
let scan = null;
let particles = [];

function yawOf(q) { return 2 * Math.atan2(q.z, q.w); }

function decodeBase64(text) {
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  return bytes;
}

function onGrid(message) {
  const data = decodeBase64(message.data);
  const width = message.column_count;
  const height = width > 0 ? Math.floor(data.length / message.row_stride) : 0;
  const canvas = document.createElement("canvas");
  canvas.width = Math.max(width, 1);
  canvas.height = Math.max(height, 1);
  const context = canvas.getContext("2d");
  const image = context.createImageData(canvas.width, canvas.height);
  let known = 0;
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < width; x++) {
      const value = (data[y * message.row_stride + x * message.cell_stride] << 24) >> 24;  // int8
      const pixel = ((height - 1 - y) * width + x) * 4;  // grid rows go up, canvas rows down
      let shade = 158;                                   // unknown
      if (value >= 65) { shade = 17; known++; } else if (value >= 0) { shade = 250; known++; }
      image.data[pixel] = image.data[pixel + 1] = image.data[pixel + 2] = shade;
      image.data[pixel + 3] = 255;
    }
  }
  context.putImageData(image, 0, 0);
  mapImage = canvas;
  grid = { originX: message.pose.position.x, originY: message.pose.position.y,
           cell: message.cell_size.x, width, height };
  state.map = { width, height, cell: message.cell_size.x };
  state.mapKnownCells = known;
  document.getElementById("map-info").textContent =
      `${width}×${height} cells of ${message.cell_size.x.toFixed(2)} m`;
}

function onScan(message) {
  const yaw0 = yawOf(message.pose.orientation);
  const step = message.ranges.length > 1
      ? (message.end_angle - message.start_angle) / (message.ranges.length - 1) : 0;
  const points = [];
  message.ranges.forEach((range, i) => {
    if (!(range > 0)) return;  // 0: no return in that bearing bin
    const angle = yaw0 + message.start_angle + i * step;
    points.push([message.pose.position.x + range * Math.cos(angle),
                 message.pose.position.y + range * Math.sin(angle)]);
  });
  scan = points;
  state.scanPoints = points.length;
}

function onPose(message) {
  const p = message.pose.position;
  state.pose = { x: p.x, y: p.y, yaw: yawOf(message.pose.orientation) };
  document.getElementById("pose").textContent =
      `pose: x ${p.x.toFixed(3)} m  y ${p.y.toFixed(3)} m  yaw ${state.pose.yaw.toFixed(3)} rad`;
}

function onFactor(message) {
  const t = message.timestamp.sec + message.timestamp.nsec * 1e-9;
  state.factors.push([t, message.factor]);
  if (state.factors.length > 600) state.factors.shift();
  document.getElementById("factor-now").textContent =
      `a = ${message.factor.toFixed(3)}   Neff = ${message.neff.toFixed(1)}   updates = ${message.updates}`;
  drawFactor();
}

function onStatus(message) {
  state.health = message.message;
  document.getElementById("health").textContent = message.message.split(" ").join("\n");
}

function drawFactor() {
  const canvas = document.getElementById("factor");
  const context = canvas.getContext("2d");
  context.clearRect(0, 0, canvas.width, canvas.height);
  context.strokeStyle = "#ddd";
  for (const a of [0.25, 0.5, 0.75]) {
    context.beginPath();
    context.moveTo(0, canvas.height * (1 - a));
    context.lineTo(canvas.width, canvas.height * (1 - a));
    context.stroke();
  }
  if (state.factors.length < 2) return;
  const t0 = state.factors[0][0];
  const span = Math.max(state.factors[state.factors.length - 1][0] - t0, 1e-6);
  context.strokeStyle = "#6a1b9a";
  context.lineWidth = 2;
  context.beginPath();
  state.factors.forEach(([t, a], i) => {
    const x = ((t - t0) / span) * (canvas.width - 4) + 2;
    const y = (1 - a) * (canvas.height - 4) + 2;
    if (i === 0) context.moveTo(x, y); else context.lineTo(x, y);
  });
  context.stroke();
}

function drawMap() {
  const canvas = document.getElementById("map");
  const context = canvas.getContext("2d");
  context.fillStyle = "#9e9e9e";
  context.fillRect(0, 0, canvas.width, canvas.height);
  if (!grid) return;
  // Fit the map into the canvas, keeping its aspect.
  const scale = Math.min(canvas.width / grid.width, canvas.height / grid.height);
  const offsetX = (canvas.width - grid.width * scale) / 2;
  const offsetY = (canvas.height - grid.height * scale) / 2;
  context.imageSmoothingEnabled = false;
  context.drawImage(mapImage, offsetX, offsetY, grid.width * scale, grid.height * scale);
  const toCanvas = (x, y) => [offsetX + ((x - grid.originX) / grid.cell) * scale,
                              offsetY + (grid.height - (y - grid.originY) / grid.cell) * scale];
  if (scan) {
    context.fillStyle = "#e53935";
    for (const [x, y] of scan) {
      const [u, v] = toCanvas(x, y);
      context.fillRect(u - 1, v - 1, 2, 2);
    }
  }
  if (state.pose) {
    const [u, v] = toCanvas(state.pose.x, state.pose.y);
    const r = Math.max(14, (0.3 / grid.cell) * scale);
    context.fillStyle = "#43a047";
    context.strokeStyle = "#1b5e20";
    context.beginPath();
    context.moveTo(u + r * Math.cos(-state.pose.yaw), v + r * Math.sin(-state.pose.yaw));
    context.lineTo(u + r * 0.6 * Math.cos(-state.pose.yaw + 2.5), v + r * 0.6 * Math.sin(-state.pose.yaw + 2.5));
    context.lineTo(u + r * 0.6 * Math.cos(-state.pose.yaw - 2.5), v + r * 0.6 * Math.sin(-state.pose.yaw - 2.5));
    context.closePath();
    context.fill();
    context.stroke();
  }
  context.fillStyle = "#1e88e5";  // the particles on top of the robot they surround
  for (const [x, y] of particles) {
    const [u, v] = toCanvas(x, y);
    context.fillRect(u - 1.5, v - 1.5, 3, 3);
  }
}

function handleMessage(topic, message) {
  state.messages++;
  if (topic === "/map") onGrid(message);
  else if (topic === "/scan") onScan(message);
  else if (topic === "/particles") {
    particles = message.poses.map((p) => [p.position.x, p.position.y]);
    state.particles = particles.length;
  } else if (topic === "/pose") onPose(message);
  else if (topic === "/doa/factor") onFactor(message);
  else if (topic === "/status") onStatus(message);
}

function connect() {
  const url = location.origin.replace(/^http/, "ws") + "/";
  const socket = new WebSocket(url, ["foxglove.websocket.v1"]);
  socket.binaryType = "arraybuffer";
  const badge = document.getElementById("connection");
  const decoder = new TextDecoder();
  let nextSubscription = 1;
  socket.onopen = () => {
    state.connected = true;
    badge.textContent = "live";
    badge.className = "badge ok";
  };
  socket.onclose = () => {
    state.connected = false;
    badge.textContent = "disconnected — retrying";
    badge.className = "badge bad";
    channelsById.clear();
    topicBySubscription.clear();
    setTimeout(connect, 2000);
  };
  socket.onmessage = (event) => {
    if (typeof event.data === "string") {
      const message = JSON.parse(event.data);
      if (message.op === "advertise") {
        const subscriptions = [];
        for (const channel of message.channels) {
          channelsById.set(channel.id, channel.topic);
          if (topicsWanted.includes(channel.topic)) {
            const id = nextSubscription++;
            topicBySubscription.set(id, channel.topic);
            subscriptions.push({ id, channelId: channel.id });
          }
        }
        socket.send(JSON.stringify({ op: "subscribe", subscriptions }));
      } else if (message.op === "status" && message.level >= 2) {
        state.errors.push(message.message);
      }
      return;
    }
    const view = new DataView(event.data);
    if (view.byteLength < 13 || view.getUint8(0) !== 1) return;
    const topic = topicBySubscription.get(view.getUint32(1, true));
    if (!topic) return;
    handleMessage(topic, JSON.parse(decoder.decode(new Uint8Array(event.data, 13))));
  };
}

function frame() {
  drawMap();
  requestAnimationFrame(frame);
}

connect();
requestAnimationFrame(frame);
