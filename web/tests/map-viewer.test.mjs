// The reachability-map viewer (`mobimo view map.h5`) in Debian's Chromium, against the map file
// read independently (h5dump, the HDF5 tools: the raw entry_cell and entry_w datasets): as many
// voxels drawn as the file has non-empty position voxels; every drawn cube, seen from the drawn
// root link (urdf-loader's forward kinematics), at the centre of one of the file's voxels; each
// voxel's colour the colour of its highest manipulability on the red-green scale, on screen (a
// pixel read back from the canvas where three.js's ray cast finds that voxel in front). An
// inverse map with the stance of `reach stance --json`: the same voxels, the robot's stance
// frame drawn where the stance puts it.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { check, ensureDir, launchChromium, loadPlaywright, parseArgs, skip, startViewer as startViewerOf } from './harness.mjs';

const args = parseArgs(process.argv);
if (!existsSync('web/node_modules/playwright-core')) skip('web/node_modules missing (run ./mobimo.sh setup)');
if (!existsSync(join(args.web, 'viewer.html'))) throw new Error(`${args.web}/viewer.html missing: the build did not bundle web/`);
const H5DUMP = process.env.MOBIMO_H5DUMP || '/usr/bin/h5dump';
if (!existsSync(H5DUMP)) skip(`${H5DUMP} missing (run ./mobimo.sh setup: Debian hdf5-tools)`);
const artifacts = ensureDir(args.artifacts);
const work = mkdtempSync(join(tmpdir(), 'mobimo-map-view-'));
const mobimo = (...a) => execFileSync(args.mobimo, a, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] });

// The file's voxels from its raw datasets: cell key = 3 x 16-bit voxel index (offset 2^15,
// x highest) then 16 bits of orientation bin; centre = (index + 1/2) * voxel edge.
function voxelsOfFile(file, voxel) {
  const raw = (name) => {
    const out = join(work, `${name}.bin`);
    execFileSync(H5DUMP, ['-d', `/${name}`, '-b', 'LE', '-o', out, file], { stdio: 'ignore' });
    return readFileSync(out);
  };
  const cells = raw('entry_cell');
  const w = raw('entry_w');
  const best = new Map();
  for (let e = 0; e < w.length / 4; ++e) {
    const key = cells.readBigUInt64LE(8 * e) >> 16n;
    best.set(key, Math.max(best.get(key) ?? -Infinity, w.readFloatLE(4 * e)));
  }
  const centre = (key) => [32n, 16n, 0n].map((s) => (Number((key >> s) & 0xffffn) - 32768 + 0.5) * voxel);
  return [...best].map(([key, manipulability]) => ({ centre: centre(key), manipulability }));
}

// red (low) -> green (high): hue 0-120 deg, saturation 0.85, lightness 0.45 (docs/reach.md)
function expectedColor(t) {
  const h = (120 * t) / 60, c = (1 - Math.abs(2 * 0.45 - 1)) * 0.85, x = c * (1 - Math.abs((h % 2) - 1)), m = 0.45 - c / 2;
  const [r, g] = h < 1 ? [c, x] : [x, c];
  return [r + m, g + m, m].map((v) => Math.round(v * 255));
}

const startViewer = (viewArgs) => startViewerOf(args.mobimo, args.web, viewArgs);

async function openViewer(browser, viewArgs) {
  const viewer = await startViewer(viewArgs);
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
  await page.goto(`http://127.0.0.1:${viewer.port}/`);
  await page.waitForFunction(() => window.mobimoViewer.state.ready && window.mobimoViewer.state.robot, null, { timeout: 30000 });
  return { page, stop: async () => { await page.close(); viewer.stop(); } };
}

// Every drawn cube seen from the drawn root link, matched to the file's voxel centres.
async function drawnInRoot(page, root) {
  return page.evaluate((name) => window.mobimoViewer.voxelsInLinkFrame(name), root);
}
const keyOf = (p, voxel) => p.map((v) => Math.round(v / voxel - 0.5)).join(',');

let failed = null;
const playwright = await loadPlaywright();
const browser = await launchChromium(playwright);
try {
  const rm = join(work, 'rm.h5');
  const irm = join(work, 'irm.h5');
  mobimo('reach', 'build', '--robot', 'models/omnirob.urdf', '--root', 'lwr_link_0', '--tip', 'tcp', '--mode', 'arm',
    '--step', 'default=0.8', '--voxel', '0.1', '--out', rm);
  const voxel = 0.1;
  const fileVoxels = voxelsOfFile(rm, voxel);
  const info = JSON.parse(mobimo('reach', 'info', rm, '--json'));
  check(fileVoxels.length === info.voxels, `h5dump and reach info agree: ${fileVoxels.length} non-empty voxels`);

  // the forward map, coloured by manipulability
  {
    const { page, stop } = await openViewer(browser, [rm]);
    const count = await page.evaluate(() => window.mobimoViewer.voxelCount());
    check(count === fileVoxels.length, `the viewer draws ${count} voxels, the file has ${fileVoxels.length}`);
    const drawn = await drawnInRoot(page, 'lwr_link_0');
    const byKey = new Map(fileVoxels.map((v) => [keyOf(v.centre, voxel), v]));
    let worst = 0;
    let unmatched = 0;
    for (const d of drawn) {
      const v = byKey.get(keyOf(d.centre, voxel));
      if (!v) { unmatched += 1; continue; }
      worst = Math.max(worst, Math.hypot(...d.centre.map((c, k) => c - v.centre[k])));
    }
    check(unmatched === 0 && new Set(drawn.map((d) => keyOf(d.centre, voxel))).size === drawn.length,
      'every drawn cube is one voxel of the file, each once');
    check(worst < 1e-6, `each cube sits at its voxel's centre in the drawn lwr_link_0 frame (worst ${worst.toExponential(2)} m)`);
    const ws = fileVoxels.map((v) => v.manipulability);
    const [lo, hi] = [Math.min(...ws), Math.max(...ws)];
    let worstColor = 0;
    for (const d of drawn) {
      const v = byKey.get(keyOf(d.centre, voxel));
      const want = expectedColor((v.manipulability - lo) / (hi - lo));
      worstColor = Math.max(worstColor, ...d.color.map((c, k) => Math.abs(c - want[k])));
    }
    check(worstColor <= 2, `every voxel has the colour of its highest manipulability (worst ${worstColor}/255)`);
    // on screen: the voxel in front at the middle of the canvas has its colour there
    const seen = await page.evaluate(() => {
      const v = window.mobimoViewer;
      const canvas = document.querySelector('#stage canvas');
      for (const [fx, fy] of [[0.5, 0.5], [0.45, 0.5], [0.55, 0.45], [0.5, 0.6]]) {
        const [x, y] = [Math.round(canvas.width * fx), Math.round(canvas.height * fy)];
        const i = v.voxelAtPixel(x, y);
        if (i !== null) return { i, pixel: v.pixel(x, y), color: v.voxelColor(i) };
      }
      return null;
    });
    check(seen !== null && seen.pixel.every((c, k) => Math.abs(c - seen.color[k]) <= 3),
      `the canvas shows voxel ${seen?.i}'s colour where it is in front (${JSON.stringify(seen?.pixel)} vs ${JSON.stringify(seen?.color)})`);
    await page.screenshot({ path: join(artifacts, 'viewer-map.png') });
    await stop();
  }

  // the reachability index from the file's orientation bins (map bin 0.3 rad)
  {
    const out = join(work, 'reach-view.json');
    mobimo('view', rm, '--color', 'reachability', '--data-out', out);
    const data = JSON.parse(readFileSync(out, 'utf8'));
    const cells = readFileSync(join(work, 'entry_cell.bin'));  // written by voxelsOfFile
    const bins = new Map();  // position voxel key -> orientation bins reached
    for (let e = 0; e < cells.length / 8; ++e) {
      const c = cells.readBigUInt64LE(8 * e);
      if (!bins.has(c >> 16n)) bins.set(c >> 16n, new Set());
      bins.get(c >> 16n).add(c & 0xffffn);
    }
    const nr = Math.ceil((2 * Math.PI) / 0.3), np = Math.ceil(Math.PI / 0.3) + 1;
    // the view lists its voxels in key order, as sorting the file's keys does
    const keys = [...bins.keys()].sort((a, b) => (a < b ? -1 : a > b ? 1 : 0));
    let worst = data.voxels.reachability.length === keys.length ? 0 : Infinity;
    keys.forEach((key, i) => {
      worst = Math.max(worst, Math.abs(data.voxels.reachability[i] - (100 * bins.get(key).size) / (nr * np * nr)));
    });
    check(data.voxels.color_by === 'reachability' && worst < 1e-9,
      `--color reachability: each voxel's index is the share of its file bins (worst ${worst.toExponential(1)} %)`);
  }

  // the inverse map with the chosen stance
  {
    mobimo('reach', 'invert', rm, '--out', irm);
    const stanceFile = join(work, 'stance.json');
    writeFileSync(stanceFile, mobimo('reach', 'stance', irm, '--grasp', '0.6,0.2,0.8,0,1.57,0', '--json'));
    const stance = JSON.parse(readFileSync(stanceFile, 'utf8'));
    check(stance.found, `reach stance found a stance (${stance.stance.map((v) => v.toFixed(3)).join(', ')})`);
    const { page, stop } = await openViewer(browser, [irm, '--stance', stanceFile, '--grasp', '0.6,0.2,0.8,0,1.57,0']);
    check(await page.evaluate(() => window.mobimoViewer.voxelCount()) === fileVoxels.length,
      'the inverse map draws its forward map\'s voxels');
    const base = await page.evaluate(() => window.mobimoViewer.linkPose('base_link'));
    const [x, y, yaw] = stance.stance;
    const dyaw = Math.atan2(Math.sin(base.yaw - yaw), Math.cos(base.yaw - yaw));
    check(Math.hypot(base.position[0] - x, base.position[1] - y) < 1e-6 && Math.abs(base.position[2]) < 1e-6 && Math.abs(dyaw) < 1e-6,
      `the drawn base_link stands at the stance (${base.position.map((v) => v.toFixed(3)).join(', ')}, yaw ${base.yaw.toFixed(3)})`);
    const tcp = await page.evaluate(() => window.mobimoViewer.linkPose('tcp'));
    check(Math.hypot(tcp.position[0] - 0.6, tcp.position[1] - 0.2, tcp.position[2] - 0.8) < 1e-3,
      `the drawn tcp reaches the grasp (${tcp.position.map((v) => v.toFixed(4)).join(', ')})`);
    const drawn = await drawnInRoot(page, 'lwr_link_0');
    const fileKeys = new Set(fileVoxels.map((v) => keyOf(v.centre, voxel)));
    check(drawn.every((d) => fileKeys.has(keyOf(d.centre, voxel))), 'its voxels, seen from the drawn lwr_link_0, are the file\'s');
    await page.screenshot({ path: join(artifacts, 'viewer-map-stance.png') });
    await stop();
  }
} catch (error) {
  failed = error;
} finally {
  await browser.close();
  rmSync(work, { recursive: true, force: true });
}
if (failed) {
  console.error(failed.stack || String(failed));
  process.exit(1);
}
