// Times Kalidokit's Pose.solve (npm `kalidokit`, the pinned devDependency) on MediaPipe Pose
// world landmarks, the peer of `keyrig bench` in bench/run.sh.
//   node bench/kalidokit_bench.mjs LANDMARKS.json [--min-frames N] [--min-time S]
// LANDMARKS: {"fps": N, "frames": [[{x, y, z, visibility} x 33], ...]} or a bare array of frames
// (what `keyrig demo` and MediaPipe's world landmarks give). Kalidokit also wants the 2D image
// landmarks (it uses them for the hip position and leg visibility); we derive them from the world
// landmarks by a fixed orthographic projection into [0, 1] image coordinates, before timing.
// Method: one warm-up pass over the clip (the JIT compiles the hot paths), then whole passes
// until at least --min-frames frames (default 1000) and --min-time seconds (default 1) are timed.
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const Kalidokit = require("kalidokit/dist/kalidokit.umd.js");

const args = process.argv.slice(2);
if (args.length < 1) {
  console.error("usage: node bench/kalidokit_bench.mjs LANDMARKS.json [--min-frames N] [--min-time S]");
  process.exit(64);
}
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? Number(args[i + 1]) : dflt;
};
const minFrames = opt("--min-frames", 1000);
const minTime = opt("--min-time", 1.0);

const doc = JSON.parse(readFileSync(args[0], "utf8"));
const frames = Array.isArray(doc) ? doc : doc.frames;
if (!Array.isArray(frames) || frames.length === 0 || frames[0].length !== 33) {
  console.error(`kalidokit_bench: ${args[0]}: expected frames of 33 MediaPipe world landmarks`);
  process.exit(65);
}
const lm3d = frames.map((f) => f.map((p) => ({ x: p.x, y: p.y, z: p.z, visibility: p.visibility ?? 1 })));
const lm2d = lm3d.map((f) => f.map((p) => ({ x: 0.5 + p.x / 2.5, y: 0.5 + p.y / 2.5, z: p.z, visibility: p.visibility })));

let sink = 0;
const pass = () => {
  for (let i = 0; i < lm3d.length; ++i) {
    const r = Kalidokit.Pose.solve(lm3d[i], lm2d[i], { runtime: "mediapipe", enableLegs: true });
    sink += r.Hips.rotation.y + r.RightUpperArm.x;
  }
};
pass(); // warm-up
let timed = 0;
let passes = 0;
const start = process.hrtime.bigint();
const cpuStart = process.cpuUsage();
let elapsed = 0;
do {
  pass();
  ++passes;
  timed += lm3d.length;
  elapsed = Number(process.hrtime.bigint() - start) * 1e-9;
} while (timed < minFrames || elapsed < minTime);
const cpu = process.cpuUsage(cpuStart); // µs, user + system, all of node's threads (JIT, GC)
const us = (elapsed * 1e6) / timed;
console.log(`kalidokit bench: ${args[0]}: ${lm3d.length} frames x ${passes} passes after 1 warm-up pass, ${elapsed.toFixed(3)} s (checksum ${sink.toFixed(3)})`);
console.log(`kalidokit bench: Pose.solve ${us.toFixed(3)} µs/frame, ${(1e6 / us).toFixed(0)} frames/s`);
console.log(`kalidokit bench: CPU time ${((cpu.user + cpu.system) / timed).toFixed(3)} µs/frame`);
