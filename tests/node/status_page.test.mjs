// The status page in headless Chromium (Debian's chromium, driven by playwright-core): it
// loads from the live view's port, connects over the Foxglove protocol, draws a map with
// known cells, the robot's pose, the scan and the factor a, and shows the health line. The
// screenshot is kept as a test artifact (DOA_WORK_DIR/status-page/status-page.png;
// docs/status-page.png is a copy).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {test} from 'node:test';
import {chromium} from 'playwright-core';

import {simulateReplay, sleep, startDaemon, workDir} from './harness.mjs';

const chromiumPath = process.env.DOA_CHROMIUM ?? '/usr/bin/chromium';

test('status page: map, pose, scan, factor a, health', {timeout: 120000}, async (t) => {
  if (!fs.existsSync(chromiumPath)) {
    t.skip(`no Chromium at ${chromiumPath} (toolchain/install-deps installs Debian's chromium)`);
    return;
  }
  const dir = workDir('status-page');
  const {replay} = simulateReplay(dir);
  const out = path.join(dir, 'out');
  const daemon = await startDaemon({replay, out, extraArgs: ['--speed', '1.5']});
  const browser = await chromium.launch(
      {executablePath: chromiumPath, args: ['--no-sandbox', '--disable-gpu']});
  try {
    const page = await browser.newPage({viewport: {width: 1200, height: 700}});
    const consoleErrors = [];
    page.on('console', (message) => {
      if (message.type() === 'error') consoleErrors.push(message.text());
    });
    page.on('pageerror', (error) => consoleErrors.push(error.message));
    const response = await page.goto(`http://127.0.0.1:${daemon.port}/`);
    assert.equal(response.status(), 200);
    assert.equal(await page.title(), 'doa-slamd');
    // Let the robot drive a while so the map has grown.
    await page.waitForFunction(() => {
      const s = window.doaStatus;
      return s.connected && s.mapKnownCells > 2000 && s.pose && s.scanPoints > 200 &&
          s.particles > 0 && s.factors.length > 20 && s.health.includes('state=running');
    }, null, {timeout: 60000});
    await sleep(8000);
    const state = await page.evaluate(() => window.doaStatus);
    // The canvas really shows it: dark (walls), light (free) and the robot's green.
    const pixels = await page.evaluate(() => {
      const canvas = document.getElementById('map');
      const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
      let dark = 0, light = 0, green = 0, red = 0;
      for (let i = 0; i < data.length; i += 4) {
        const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
        if (r < 40 && g < 40 && b < 40)
          dark++;
        else if (r > 240 && g > 240 && b > 240)
          light++;
        if (g > 140 && r < 100 && b < 100) green++;
        if (r > 200 && g < 90 && b < 90) red++;
      }
      return {dark, light, green, red};
    });
    const poseText = await page.textContent('#pose');
    const healthText = await page.textContent('#health');
    const screenshot = path.join(dir, 'status-page.png');
    await page.screenshot({path: screenshot});
    console.log(`status page: ${JSON.stringify({
      map: state.map,
      known: state.mapKnownCells,
      scan: state.scanPoints,
      particles: state.particles,
      factors: state.factors.length,
      pixels
    })}`);
    console.log(`screenshot: ${screenshot}`);
    assert.deepEqual(consoleErrors, []);
    assert.ok(pixels.dark > 500, `walls drawn: ${pixels.dark} dark pixels`);
    assert.ok(pixels.light > 5000, `free space drawn: ${pixels.light} light pixels`);
    assert.ok(pixels.green > 20, `the robot drawn: ${pixels.green} green pixels`);
    assert.ok(pixels.red > 50, `the scan drawn: ${pixels.red} red pixels`);
    assert.match(poseText, /pose: x -?\d+\.\d{3} m {2}y -?\d+\.\d{3} m {2}yaw/);
    assert.match(healthText, /lidar=ok/);
    assert.ok(fs.statSync(screenshot).size > 10000);
  } finally {
    await browser.close();
    daemon.child.kill('SIGTERM');
    await daemon.exited;
  }
});
