// Plays the baked clip of a deltamush GLB in three.js and compares the displayed vertex
// positions (base + weighted morph targets, node world matrix) with the OBJ frames.
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import fs from 'fs';
const [glbPath, objDir, reportPath] = process.argv.slice(2);
const buf = fs.readFileSync(glbPath);
const ab = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
const report = JSON.parse(fs.readFileSync(reportPath));
function readObj(path) {
  return fs.readFileSync(path, 'utf8').split('\n').filter(l => l.startsWith('v ')).map(l => l.split(/\s+/).slice(1, 4).map(Number));
}
new GLTFLoader().parse(ab, '', (gltf) => {
  const clip = gltf.animations.find(a => a.name.endsWith('(deltamush)'));
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce); action.clampWhenFinished = true; action.play();
  let mesh; gltf.scene.traverse(o => { if (o.isMesh) mesh = o; });
  console.log('mesh', mesh.type, 'targets', mesh.geometry.morphAttributes.position.length, 'relative', mesh.geometry.morphTargetsRelative, 'clip', clip.name, clip.duration);
  const base = mesh.geometry.attributes.position, morph = mesh.geometry.morphAttributes.position;
  let worst = 0;
  report.frames.forEach((f, k) => {
    mixer.setTime(f.time); gltf.scene.updateMatrixWorld(true);
    const obj = readObj(`${objDir}/frame_${String(k).padStart(4, '0')}.obj`);
    const infl = mesh.morphTargetInfluences;
    let err = 0;
    for (let v = 0; v < base.count; v++) {
      const p = new THREE.Vector3().fromBufferAttribute(base, v);
      infl.forEach((w, t) => { if (w) p.addScaledVector(new THREE.Vector3().fromBufferAttribute(morph[t], v), w); });
      p.applyMatrix4(mesh.matrixWorld);
      err = Math.max(err, p.distanceTo(new THREE.Vector3(...obj[v])));
    }
    worst = Math.max(worst, err);
    if (k < 3 || k == report.frames.length - 1) console.log(`frame ${k} t=${f.time}: max |three.js - OBJ| = ${err.toExponential(2)}, influences>0: ${infl.filter(w => w > 0).length}`);
  });
  console.log('worst over', report.frames.length, 'frames:', worst.toExponential(2));
}, e => { console.error('load failed', e); process.exit(1); });
