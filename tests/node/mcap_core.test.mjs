// doa-slam's recordings read by the independent reader @mcap/core: the daemon's recording of a
// lossless replay, the simulator's (doa-sim run --mcap), a copy cut in the middle, and the
// recording of a daemon killed with SIGKILL. For each: channels, schemas, message counts (the
// same as doa-mcap info, our own reader, reports) and every CRC checked.
import {McapIndexedReader, McapStreamReader} from '@mcap/core';
import {decompress} from 'fzstd';
import assert from 'node:assert/strict';
import {execFileSync} from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import {test} from 'node:test';

import {bin, simulateReplay, sleep, startDaemon, workDir} from './harness.mjs';

const decompressHandlers = {
  zstd: (data, size) => decompress(data, new Uint8Array(Number(size))),
};

// Our reader's account: per-topic message counts, closed or not.
function ourInfo(file) {
  const text = execFileSync(bin('doa-mcap'), ['info', file]).toString();
  const counts = {};
  // A channel announced without a message yet is not counted: the streaming reader's counts
  // come from the messages it sees.
  for (const match of text.matchAll(/^channel \d+ (\S+) .* messages=(\d+)/gm))
    if (Number(match[2]) > 0) counts[match[1]] = Number(match[2]);
  return {counts, closed: /closed=yes/.test(text), text};
}

// Every record through the streaming reader with CRC validation; per-topic counts.
function streamCounts(bytes) {
  const reader = new McapStreamReader({decompressHandlers, validateCrcs: true});
  reader.append(bytes);
  const topics = new Map();
  const counts = {};
  let record;
  let sawFooter = false;
  while ((record = reader.nextRecord())) {
    if (record.type === 'Channel') topics.set(record.id, record.topic);
    if (record.type === 'Message') {
      const topic = topics.get(record.channelId);
      counts[topic] = (counts[topic] ?? 0) + 1;
    }
    if (record.type === 'Footer') sawFooter = true;
  }
  return {counts, done: reader.done(), sawFooter};
}

async function indexedCounts(bytes) {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await McapIndexedReader.Initialize({readable, decompressHandlers});
  const counts = {};
  for await (const message of reader.readMessages({validateCrcs: true})) {
    const topic = reader.channelsById.get(message.channelId).topic;
    counts[topic] = (counts[topic] ?? 0) + 1;
  }
  return {reader, counts};
}

test(
    'recordings: @mcap/core reads what doa-slamd and doa-sim write', {timeout: 150000},
    async () => {
      const dir = workDir('mcap-core');
      const {replay, recording: simulated} = simulateReplay(dir);
      const out = path.join(dir, 'lossless');
      const daemon = await startDaemon({replay, out, extraArgs: ['--as-fast-as-possible']});
      assert.equal((await daemon.exited).code, 0, daemon.log());
      const recordings =
          fs.readdirSync(path.join(out, 'recordings')).filter((f) => f.endsWith('.mcap'));
      assert.equal(recordings.length, 1);
      const recorded = path.join(out, 'recordings', recordings[0]);

      for (const [file, expected] of [
               [recorded, ['/m10p/raw', '/can/frames', '/pose', '/tf', '/doa/factor', '/status']],
               [simulated, ['/m10p/raw', '/can/frames', '/ground_truth']],
      ]) {
        const bytes = fs.readFileSync(file);
        const ours = ourInfo(file);
        assert.ok(ours.closed, ours.text);
        const {reader, counts} = await indexedCounts(bytes);
        const topics = [...reader.channelsById.values()].map((c) => c.topic);
        assert.deepEqual(topics.sort(), [...expected].sort());
        for (const channel of reader.channelsById.values()) {
          if (channel.messageEncoding === 'json') {
            const schema = reader.schemasById.get(channel.schemaId);
            assert.equal(schema.encoding, 'jsonschema');
            assert.match(schema.name, /^(foxglove|doa)\./);
            JSON.parse(new TextDecoder().decode(schema.data));
          } else {
            assert.equal(channel.schemaId, 0);
            assert.match(channel.messageEncoding, /^doa\./);
          }
        }
        assert.deepEqual(counts, ours.counts, 'indexed read = our reader');
        const statistics = reader.statistics;
        assert.equal(
            Number(statistics.messageCount), Object.values(counts).reduce((a, b) => a + b, 0));
        const stream = streamCounts(bytes);
        assert.deepEqual(stream.counts, ours.counts, 'streamed read = our reader');
        assert.ok(stream.done && stream.sawFooter);
        assert.ok(reader.metadataIndexes.length >= 1, 'doa.replay_meta present');
      }
      // The simulator's recording holds every packet and frame of its folder.
      const meta = Object.fromEntries(fs.readFileSync(path.join(replay, 'meta.txt'), 'utf8')
                                          .split('\n')
                                          .filter((l) => l.includes('='))
                                          .map((l) => l.split('=')));
      const sim = ourInfo(simulated).counts;
      assert.equal(sim['/m10p/raw'], Number(meta.lidar_packets));
      assert.equal(sim['/can/frames'], Number(meta.can_frames));

      // A copy cut in the middle of a chunk: both readers stop at the last whole chunk.
      const bytes = fs.readFileSync(recorded);
      const cut = path.join(dir, 'cut.mcap');
      fs.writeFileSync(cut, bytes.subarray(0, Math.floor(bytes.length * 0.6)));
      const cutOurs = ourInfo(cut);
      assert.ok(!cutOurs.closed);
      const cutStream = streamCounts(fs.readFileSync(cut));
      assert.ok(!cutStream.done);
      assert.deepEqual(
          cutStream.counts, cutOurs.counts, 'cut file: the same messages from both readers');
      assert.ok(cutOurs.counts['/m10p/raw'] > 0);

      // SIGKILL while recording in real time: the file reads up to its last chunk (0.5 s period).
      const killedOut = path.join(dir, 'killed');
      const live = await startDaemon({replay, out: killedOut});
      await sleep(4000);
      live.child.kill('SIGKILL');
      assert.equal((await live.exited).signal, 'SIGKILL');
      const killedFiles = fs.readdirSync(path.join(killedOut, 'recordings'));
      const killed = path.join(killedOut, 'recordings', killedFiles[0]);
      const killedOurs = ourInfo(killed);
      assert.ok(!killedOurs.closed, 'not closed by a killed writer');
      const killedStream = streamCounts(fs.readFileSync(killed));
      assert.deepEqual(killedStream.counts, killedOurs.counts);
      assert.ok(
          killedOurs.counts['/m10p/raw'] > 2 * 200,
          `lidar reads kept: ${killedOurs.counts['/m10p/raw']}`);
      assert.ok(killedOurs.counts['/pose'] > 10);
      // ... and it replays: doa-offline reads it to its end.
      const offline = execFileSync(bin('doa-offline'), [
                        '--log', killed, '--out', path.join(dir, 'killed-offline'), '--particles',
                        '5', '--no-map', '--quiet'
                      ]).toString();
      assert.match(offline, /scans=[1-9]\d+/);
    });
