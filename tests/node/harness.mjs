// Shared by the Node tests: where the binaries are, a simulated replay of the short office
// scenario (fixtures/liveview-office.toml), and doa-slamd in a child process with its live view
// on a free port. Environment (set by tests/node/CMakeLists.txt): DOA_BIN_DIR, DOA_WORK_DIR.
import {execFileSync, spawn} from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

export const here = path.dirname(fileURLToPath(import.meta.url));
export const binDir = process.env.DOA_BIN_DIR ?? path.join(here, '../../build/release/bin');
export const workRoot =
    process.env.DOA_WORK_DIR ?? path.join(here, '../../build/release/test-results/node');
export const fixtures = path.join(here, 'fixtures');

export function bin(name) {
  return path.join(binDir, name);
}

// A fresh folder under the work root.
export function workDir(name) {
  const dir = path.join(workRoot, name);
  fs.rmSync(dir, {recursive: true, force: true});
  fs.mkdirSync(dir, {recursive: true});
  return dir;
}

// The replay folder and its MCAP twin (doa-sim run --mcap), simulated once per work dir.
export function simulateReplay(dir) {
  const replay = path.join(dir, 'replay');
  const recording = path.join(dir, 'replay.mcap');
  execFileSync(bin('doa-sim'), [
    'run', '--scenario', path.join(fixtures, 'liveview-office.toml'), '--out', replay, '--mcap',
    recording, '--quiet'
  ]);
  return {replay, recording};
}

// Starts doa-slamd --replay; resolves once its live view listens (port parsed from the log).
export async function startDaemon(
    {replay, out, config = path.join(fixtures, 'liveview.toml'), extraArgs = []}) {
  const args = ['--replay', replay, '--out', out, '--config', config, ...extraArgs];
  const child = spawn(bin('doa-slamd'), args, {stdio: ['ignore', 'ignore', 'pipe']});
  let log = '';
  const exited =
      new Promise((resolve) => child.on('exit', (code, signal) => resolve({code, signal})));
  const port = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no live view within 15 s:\n${log}`)), 15000);
    child.stderr.on('data', (chunk) => {
      log += chunk.toString();
      const match = log.match(/live view on ws:\/\/127\.0\.0\.1:(\d+)/);
      if (match) {
        clearTimeout(timer);
        resolve(Number(match[1]));
      }
    });
    child.on('exit', () => reject(new Error(`doa-slamd exited early:\n${log}`)));
  });
  return {child, port, exited, log: () => log};
}

// The fields of the daemon's status line (doa-slamctl status, one key=value a line).
export function queryStatus(out) {
  const text = execFileSync(bin('doa-slamctl'), [
                 '--socket', path.join(out, 'doa-slamd.sock'), 'status'
               ]).toString();
  const fields = {};
  for (const line of text.split('\n')) {
    const equals = line.indexOf('=');
    if (equals > 0) fields[line.slice(0, equals).trim()] = line.slice(equals + 1).trim();
  }
  return fields;
}

// trajectory.tum: [stamp_s, x, y, yaw].
export function readTum(file) {
  return fs.readFileSync(file, 'utf8')
      .split('\n')
      .filter((l) => l && !l.startsWith('#'))
      .map((l) => {
        const [t, x, y, , , , qz, qw] = l.trim().split(/\s+/).map(Number);
        return [t, x, y, 2 * Math.atan2(qz, qw)];
      });
}

export function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}
