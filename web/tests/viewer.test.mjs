// The viewers (`mobimo view FILE`) in Debian's Chromium: the robot the page draws (urdf-loader's
// forward kinematics in three.js) stands where mobimo's own forward kinematics puts it, frame by
// frame, for a planned path (always) and an imitation trajectory (when the shared recordings are
// there). Screenshots go to ARTIFACTS/.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { check, ensureDir, launchChromium, loadPlaywright, parseArgs, skip, startViewer as startViewerOf } from './harness.mjs';

const args = parseArgs(process.argv);
if (!existsSync('web/node_modules/playwright-core')) skip('web/node_modules missing (run ./mobimo.sh setup)');
if (!existsSync(join(args.web, 'viewer.html'))) throw new Error(`${args.web}/viewer.html missing: the build did not bundle web/`);
const artifacts = ensureDir(args.artifacts);
const work = mkdtempSync(join(tmpdir(), 'mobimo-view-'));
const playwright = await loadPlaywright();
const browser = await launchChromium(playwright);

const startViewer = (viewArgs) => startViewerOf(args.mobimo, args.web, viewArgs);

// Compares the drawn link positions with mobimo's FK at the first, middle and last frame.
async function compareFrames(page, data, link, label) {
  const frames = data.frames;
  let worst = 0;
  for (const k of [0, Math.floor(frames.length / 2), frames.length - 1]) {
    await page.evaluate((i) => window.mobimoViewer.showFrame(i), k);
    const drawn = await page.evaluate((name) => window.mobimoViewer.linkPosition(name), link);
    const expected = frames[k].links[link];
    const d = Math.hypot(drawn[0] - expected[0], drawn[1] - expected[1], drawn[2] - expected[2]);
    worst = Math.max(worst, d);
  }
  check(worst < 1e-4, `${label}: the drawn ${link} is where mobimo's FK puts it (worst ${worst.toExponential(2)} m over 3 frames)`);
}

let failed = null;
try {
  // a planned path on the omniRob
  const scene = 'scenes/plan/collision_free.yaml';
  const path = join(work, 'path.json');
  execFileSync(args.mobimo, ['plan', '--scene', scene, '--planner', 'bi2rrtstar', '--time', '1', '--seed', '1', '--out', path], { stdio: 'ignore' });
  const pathData = join(work, 'path-view.json');
  execFileSync(args.mobimo, ['view', path, '--scene', scene, '--data-out', pathData]);
  const data = JSON.parse(readFileSync(pathData, 'utf8'));
  const viewer = await startViewer([path, '--scene', scene]);
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    await page.goto(`http://127.0.0.1:${viewer.port}/`);
    await page.waitForFunction(() => window.mobimoViewer.state.ready && window.mobimoViewer.state.robot, null, { timeout: 30000 });
    const ee = Object.keys(data.frames[0].links)[0];
    await compareFrames(page, data, ee, 'path viewer');
    check(await page.$('#plot svg') !== null || !data.plot, 'the path viewer plots the constraint deviation when the scene has one');
    await page.screenshot({ path: join(artifacts, 'viewer-path.png') });
    await page.close();
  } finally {
    viewer.stop();
  }
  // an imitation trajectory on the NAO beside the human
  const recording = join(process.env.MOBIMO_SHARED_DIR || '../shared', 'data', 'mocap', 'test_mocap.mvnx');
  if (existsSync(recording)) {
    const traj = join(work, 'traj.csv');
    execFileSync(args.mobimo, ['imitate', recording, '--out', traj], { stdio: 'ignore' });
    const trajData = join(work, 'traj-view.json');
    execFileSync(args.mobimo, ['view', traj, '--recording', recording, '--data-out', trajData]);
    const tdata = JSON.parse(readFileSync(trajData, 'utf8'));
    const v2 = await startViewer([traj, '--recording', recording]);
    try {
      const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
      await page.goto(`http://127.0.0.1:${v2.port}/`);
      await page.waitForFunction(() => window.mobimoViewer.state.ready && window.mobimoViewer.state.robot, null, { timeout: 30000 });
      await compareFrames(page, tdata, 'r_gripper', 'imitation viewer');
      await compareFrames(page, tdata, 'l_sole', 'imitation viewer');
      const overlay = await page.evaluate(() => window.mobimoViewer.state.overlay.children.length);
      check(overlay >= 2, `the imitation viewer draws support polygon, CoM and skeleton (${overlay} items)`);
      await page.screenshot({ path: join(artifacts, 'viewer-imitation.png') });
      await page.close();
    } finally {
      v2.stop();
    }
  } else {
    console.log(`note: ${recording} absent; the imitation viewer part is skipped`);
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
