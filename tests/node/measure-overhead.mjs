#!/usr/bin/env node
// What the live view and the recorder cost the daemon: doa-slamd replays the short office
// scenario (fixtures/liveview-office.toml) in real time twice per mode, alternating:
//   off : [liveview] and [record] off
//   on  : both on, a Foxglove client (@foxglove/ws-protocol) subscribed to every channel
// and prints, per mode, the filter update time (status.log's update_ms, sampled every 0.1 s,
// and update_ms_max), scans dropped, and the trajectory's RMSE against a lossless replay.
// usage: node tests/node/measure-overhead.mjs [BUILD_DIR] (default build/release)
import fs from "node:fs";
import path from "node:path";
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
import { readTum, simulateReplay, sleep, startDaemon, here } from "./harness.mjs";

const { FoxgloveClient } = wsProtocol;
const buildDir = path.resolve(process.argv[2] ?? path.join(here, "../../build/release"));
process.env.DOA_BIN_DIR = path.join(buildDir, "bin");
const work = path.join(buildDir, "measure-overhead");
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const { replay } = simulateReplay(work);

const base = fs.readFileSync(path.join(here, "fixtures/liveview.toml"), "utf8")
    .replace("status_period_s = 0.5", "status_period_s = 0.1");
const configs = {
  off: base.replace(/\[liveview\]\nenabled = true/, "[liveview]\nenabled = false")
           .replace(/\[record\]\nenabled = true/, "[record]\nenabled = false"),
  on: base,
};
for (const [mode, text] of Object.entries(configs)) fs.writeFileSync(path.join(work, `${mode}.toml`), text);

async function run(mode, index, extra = []) {
  const out = path.join(work, `${mode}-${index}`);
  const config = path.join(work, `${mode}.toml`);
  // The off mode has no live view to wait for: start it directly.
  if (mode !== "on") {
    const { spawn } = await import("node:child_process");
    const child = spawn(path.join(buildDir, "bin/doa-slamd"),
                        ["--replay", replay, "--out", out, "--config", config, ...extra],
                        { stdio: "ignore" });
    await new Promise((resolve) => child.on("exit", resolve));
    return out;
  }
  const daemon = await startDaemon({ replay, out, config, extraArgs: extra });
  const client = new FoxgloveClient({ ws: new WebSocket(`ws://127.0.0.1:${daemon.port}`,
                                                        [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  let messages = 0;
  client.on("advertise", (channels) => channels.forEach((c) => client.subscribe(c.id)));
  client.on("message", () => messages++);
  await daemon.exited;
  client.close();
  fs.writeFileSync(path.join(out, "client-messages.txt"), `${messages}\n`);
  return out;
}

function statusFields(line) {
  return Object.fromEntries(line.split(" ").filter((w) => w.includes("=")).map((w) => w.split("=")));
}

function summarise(out, reference) {
  const lines = fs.readFileSync(path.join(out, "status.log"), "utf8").trim().split("\n").map(statusFields);
  const samples = lines.map((f) => Number(f.update_ms)).filter((v) => v > 0).sort((a, b) => a - b);
  const last = lines[lines.length - 1];
  const at = (p) => samples[Math.min(samples.length - 1, Math.floor(p * samples.length))];
  const trajectory = readTum(path.join(out, "latest", "trajectory.tum"));
  const byStamp = new Map(reference.map((p) => [Math.round(p[0] * 1e6), p]));
  let sum = 0;
  let n = 0;
  for (const [t, x, y] of trajectory) {
    const r = byStamp.get(Math.round(t * 1e6));
    if (!r) continue;
    sum += (r[1] - x) ** 2 + (r[2] - y) ** 2;
    n++;
  }
  const messages = fs.existsSync(path.join(out, "client-messages.txt"))
      ? Number(fs.readFileSync(path.join(out, "client-messages.txt"), "utf8")) : 0;
  return { p50: at(0.5), p90: at(0.9), max: Number(last.update_ms_max), updates: Number(last.slam_updates),
           scans: Number(last.slam_scans), dropped: Number(last.dropped_late) + Number(last.scan_drops),
           rmse: Math.sqrt(sum / Math.max(n, 1)), compared: n, messages,
           recorded_mb: Number(last.record_mb ?? 0), liveview_drops: Number(last.liveview_drops ?? 0) };
}

fs.copyFileSync(path.join(work, "off.toml"), path.join(work, "reference.toml"));
const referenceOut = await run("reference", 0, ["--as-fast-as-possible"]);
const reference = readTum(path.join(referenceOut, "latest", "trajectory.tum"));
const results = { off: [], on: [] };
for (let i = 0; i < 2; i++) {
  for (const mode of ["off", "on"]) {
    const out = await run(mode, i);
    results[mode].push(summarise(out, reference));
    await sleep(500);
  }
}
const load = fs.readFileSync("/proc/loadavg", "utf8").split(" ")[0];
for (const [mode, runs] of Object.entries(results)) {
  for (const r of runs) {
    console.log(`${mode}: update_ms p50=${r.p50.toFixed(2)} p90=${r.p90.toFixed(2)} max=${r.max.toFixed(2)} ` +
                `updates=${r.updates} scans=${r.scans} dropped=${r.dropped} ` +
                `rmse_vs_lossless_m=${r.rmse.toFixed(4)} (${r.compared} poses) client_messages=${r.messages} ` +
                `liveview_drops=${r.liveview_drops} recorded_mb=${r.recorded_mb.toFixed(2)}`);
  }
}
console.log(`host: ${(await import("node:os")).cpus().length} cores, load average ${load}`);
