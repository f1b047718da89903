// doa-slamd's live view with real clients: @foxglove/ws-protocol's FoxgloveClient (what
// Foxglove Studio uses) subscribes to every channel of a replay played in real time; every
// message must validate against its channel's JSON schema, the foxglove.* schemas must be the
// ones @foxglove/schemas ships, and the /pose stream must match trajectory.tum. Bad clients:
// invalid JSON, an unknown op, a subscription to a channel that does not exist, a binary
// message, malformed WebSocket frames, no subprotocol, and a client that stops reading — each
// gets an error or is closed or loses messages (counted in status), and the daemon goes on.
import foxgloveSchemas from '@foxglove/schemas/jsonschema.js';
import wsProtocol from '@foxglove/ws-protocol';
import Ajv from 'ajv';
import assert from 'node:assert/strict';
import net from 'node:net';
import path from 'node:path';
import {test} from 'node:test';
import WebSocket from 'ws';

import {queryStatus, readTum, simulateReplay, sleep, startDaemon, workDir} from './harness.mjs';

const {FoxgloveClient} = wsProtocol;
const expectedTopics = ['/map', '/pose', '/tf', '/scan', '/particles', '/doa/factor', '/status'];

// A raw TCP connection that completes the WebSocket handshake, then sends `frame` bytes.
function rawFrameClient(port, frame, {subprotocol = true} = {}) {
  return new Promise((resolve) => {
    const socket = net.connect(port, '127.0.0.1');
    let response = '';
    let upgraded = false;
    const timer = setTimeout(() => {
      socket.destroy();
      resolve({upgraded, closed: false, response});
    }, 5000);
    socket.on('connect', () => {
      socket.write(
          'GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n' +
          'Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n' +
          (subprotocol ? 'Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n' : '') + '\r\n');
    });
    socket.on('data', (data) => {
      response += data.toString('latin1');
      if (!upgraded && response.includes('\r\n\r\n')) {
        upgraded = response.startsWith('HTTP/1.1 101');
        if (upgraded && frame) socket.write(frame);
      }
    });
    socket.on('close', () => {
      clearTimeout(timer);
      resolve({upgraded, closed: true, response});
    });
    socket.on('error', () => {});
  });
}

// A masked client frame (RFC 6455 5.3) with the given first byte and payload.
function maskedFrame(firstByte, payload) {
  const mask = Buffer.from([1, 2, 3, 4]);
  const body = Buffer.from(payload);
  for (let i = 0; i < body.length; i++) body[i] ^= mask[i % 4];
  return Buffer.concat([Buffer.from([firstByte, 0x80 | body.length]), mask, body]);
}

test(
    'live view: Foxglove client, schemas, pose stream, bad clients', {timeout: 150000},
    async () => {
      const dir = workDir('foxglove-client');
      const {replay} = simulateReplay(dir);
      const out = path.join(dir, 'out');
      const daemon = await startDaemon({replay, out, extraArgs: ['--speed', '1.5']});
      const url = `ws://127.0.0.1:${daemon.port}`;
      try {
        const ajv = new Ajv({strict: false, allErrors: true});
        const validators = new Map();
        const topicOf = new Map();
        const counts = new Map();
        const invalid = [];
        const poses = [];
        const statuses = [];
        const client =
            new FoxgloveClient({ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL])});
        let serverInfo = null;
        client.on('serverInfo', (info) => {
          serverInfo = info;
        });
        client.on('status', (status) => statuses.push(status));
        const advertised = new Promise((resolve) => client.on('advertise', resolve));
        client.on('message', ({subscriptionId, data}) => {
          const topic = topicOf.get(subscriptionId);
          const message = JSON.parse(new TextDecoder().decode(data));
          counts.set(topic, (counts.get(topic) ?? 0) + 1);
          const validate = validators.get(topic);
          if (!validate(message)) invalid.push(`${topic}: ${ajv.errorsText(validate.errors)}`);
          if (topic === '/pose') {
            const q = message.pose.orientation;
            poses.push([
              message.timestamp.sec + message.timestamp.nsec * 1e-9, message.pose.position.x,
              message.pose.position.y, 2 * Math.atan2(q.z, q.w)
            ]);
          }
        });
        const channels = await advertised;
        assert.ok(serverInfo, 'serverInfo arrives before advertise');
        assert.deepEqual(channels.map((c) => c.topic).sort(), [...expectedTopics].sort());
        for (const channel of channels) {
          assert.equal(channel.encoding, 'json');
          assert.equal(channel.schemaEncoding, 'jsonschema');
          const schema = JSON.parse(channel.schema);
          if (channel.schemaName.startsWith('foxglove.')) {
            const packaged = foxgloveSchemas[channel.schemaName.slice('foxglove.'.length)];
            assert.deepEqual(
                schema, packaged, `${channel.schemaName} is @foxglove/schemas' schema`);
          }
          validators.set(channel.topic, ajv.compile(schema));
          topicOf.set(client.subscribe(channel.id), channel.topic);
        }

        // Bad requests on a second connection, while the first one streams.
        const bad =
            new FoxgloveClient({ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL])});
        const badStatuses = [];
        bad.on('status', (status) => badStatuses.push(status));
        await new Promise((resolve) => bad.on('advertise', resolve));
        const rawBad = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
        const rawStatuses = [];
        rawBad.on('message', (data, isBinary) => {
          if (!isBinary) {
            const message = JSON.parse(data.toString());
            if (message.op === 'status') rawStatuses.push(message);
          }
        });
        await new Promise((resolve) => rawBad.on('open', resolve));
        rawBad.send('this is not json');
        rawBad.send(JSON.stringify({op: 'bogus'}));
        rawBad.send(JSON.stringify({op: 'subscribe', subscriptions: [{id: 1, channelId: 999}]}));
        rawBad.send(JSON.stringify({op: 'subscribe', subscriptions: 'all'}));
        rawBad.send(JSON.stringify({op: 'getParameters', parameterNames: []}));
        rawBad.send(Buffer.from([0x01, 0, 0, 0, 0, 1, 2, 3]));
        rawBad.send(JSON.stringify([1, 2, 3]));

        // Malformed frames: a reserved opcode, and an unmasked client frame (RFC 6455 5.1), each
        // on its own connection; and a connection without the Foxglove subprotocol.
        const reserved = await rawFrameClient(daemon.port, maskedFrame(0x83, 'x'));
        const unmasked = await rawFrameClient(daemon.port, Buffer.from([0x81, 0x02, 0x7b, 0x7d]));
        const noProtocol = await rawFrameClient(daemon.port, null, {subprotocol: false});
        assert.ok(reserved.upgraded && reserved.closed, 'a reserved opcode closes that connection');
        assert.ok(unmasked.upgraded && unmasked.closed, 'an unmasked client frame closes it');
        assert.ok(
            !noProtocol.upgraded && noProtocol.response.startsWith('HTTP/1.1 400'),
            `no subprotocol: refused (${noProtocol.response.split('\r\n')[0]})`);

        // A client that subscribes to everything and stops reading: it loses messages (counted),
        // the others do not notice.
        const slow = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
        slow.on('message', (data, isBinary) => {
          if (isBinary) return;
          const message = JSON.parse(data.toString());
          if (message.op !== 'advertise') return;
          slow.send(JSON.stringify({
            op: 'subscribe',
            subscriptions: message.channels.map((c) => ({id: c.id, channelId: c.id}))
          }));
          setTimeout(() => slow._socket.pause(), 200);
        });

        await sleep(3000);
        const messages = (l) => l.map((s) => s.message).join(' | ');
        assert.match(messages(rawStatuses), /not valid JSON/);
        assert.match(messages(rawStatuses), /unknown op "bogus"/);
        assert.match(messages(rawStatuses), /channel 999 is not advertised/);
        assert.match(messages(rawStatuses), /"subscriptions" must be an array/);
        assert.match(messages(rawStatuses), /needs the parameters capability/);
        assert.match(messages(rawStatuses), /binary message \(opcode 1\) not accepted/);
        assert.match(messages(rawStatuses), /not a JSON object/);
        assert.ok(rawStatuses.every((s) => s.level === 2 || s.level === 1));
        bad.close();
        rawBad.close();

        // Let the slow client fall behind, then read the daemon's account.
        let status = {};
        for (let i = 0; i < 40; i++) {
          await sleep(500);
          status = queryStatus(out);
          if (Number(status.liveview_drops) > 0) break;
        }
        assert.ok(
            Number(status.liveview_drops) > 0,
            `the slow client lost messages: ${JSON.stringify(status)}`);
        assert.ok(
            Number(status.liveview_bad_requests) >= 7,
            `bad requests counted: ${status.liveview_bad_requests}`);
        assert.ok(
            Number(status.liveview_protocol_errors) >= 2,
            `bad frames counted: ${status.liveview_protocol_errors}`);
        assert.ok(Number(status.liveview_rejected) >= 1);
        assert.equal(status.state, 'running');
        slow.terminate();

        const {code} = await daemon.exited;  // the replay ends by itself
        assert.equal(code, 0, daemon.log());
        client.close();

        assert.deepEqual(invalid.slice(0, 5), [], 'every message validates against its schema');
        for (const topic of expectedTopics)
          assert.ok((counts.get(topic) ?? 0) > 0, `${topic} received`);
        assert.equal(
            statuses.filter((s) => s.level === 2).length, 0, 'the good client got no error');

        // The pose stream against the daemon's own trajectory: the best particle's pose at each
        // scan, as published, against its final path (the best particle may change in between).
        const trajectory = readTum(path.join(out, 'latest', 'trajectory.tum'));
        const byStamp = new Map(trajectory.map((p) => [Math.round(p[0] * 1e6), p]));
        let matched = 0;
        let worst = 0;
        const errors = [];
        for (const [t, x, y] of poses) {
          const key = Math.round(t * 1e6);  // TUM keeps microseconds
          const reference = byStamp.get(key) ?? byStamp.get(key - 1) ?? byStamp.get(key + 1);
          if (!reference) continue;
          matched++;
          const error = Math.hypot(reference[1] - x, reference[2] - y);
          errors.push(error);
          worst = Math.max(worst, error);
        }
        errors.sort((a, b) => a - b);
        const median = errors[Math.floor(errors.length / 2)];
        console.log(
            `pose stream: ${poses.length} poses, ${matched} of ${trajectory.length} trajectory ` +
            `stamps matched, median ${median.toFixed(4)} m, worst ${worst.toFixed(4)} m`);
        assert.ok(
            matched >= 0.9 * trajectory.length,
            `${matched} of ${trajectory.length} poses streamed`);
        assert.ok(median < 0.03, `median ${median} m`);
        assert.ok(worst < 0.15, `worst ${worst} m`);
        const last = poses[poses.length - 1];
        const final = trajectory[trajectory.length - 1];
        assert.ok(
            Math.abs(last[0] - final[0]) < 2e-6 &&
                Math.hypot(last[1] - final[1], last[2] - final[2]) < 1e-5,
            'the last streamed pose is the trajectory\'s last pose');
      } finally {
        daemon.child.kill('SIGTERM');
      }
    });
