// Loads a .glb with three.js's GLTFLoader (as a web viewer would, with Draco and meshopt
// decoders) and prints what it found as JSON: meshes (name, vertex count, morph target names,
// decoded POSITION and NORMAL arrays when asked), animations (name, duration, tracks), and the
// morph weights three.js's AnimationMixer gives at the requested times.
// usage: node inspect.mjs FILE.glb [--times t1,t2,...] [--positions] [--world t1,... [--triangles]]
//                                  [--materials t1,t2,...]
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/examples/jsm/loaders/DRACOLoader.js';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';

const args = process.argv.slice(2);
const file = args[0];
const times = (() => {
  const i = args.indexOf('--times');
  return i >= 0 ? args[i + 1].split(',').map(Number) : [];
})();
const withPositions = args.includes('--positions');
// --triangles (with --world): also every triangle of every mesh, in index order, as its three
// corners in world space (`triangles`, 9 numbers each, counter-clockwise as seen from the side
// that faces out) and their normals in world space (`triangleNormals`; a mesh without NORMAL
// gets each triangle's own normal, as the viewer's flat shading does), all meshes together:
// what a viewer draws, whatever the node structure.
const withTriangles = args.includes('--triangles');
// --clip N: --world plays only animation N (files with several clips that drive the same nodes).
const onlyClip = (() => {
  const i = args.indexOf('--clip');
  return i >= 0 ? Number(args[i + 1]) : -1;
})();
// --world t1,t2: at each time, every mesh's vertices in world space with its morph targets applied
// (what a viewer draws): `meshes` by name, and `ordered` in scene traversal order (names repeat).
const worldTimes = (() => {
  const i = args.indexOf('--world');
  return i >= 0 ? args[i + 1].split(',').map(Number) : [];
})();

// DRACOLoader decodes in Web Workers by default; Node has none, so decode on this thread with
// the wasm decoder three.js ships (examples/jsm/libs/draco/gltf).
class NodeDracoLoader extends DRACOLoader {
  preload() {
    return this;
  }
  async decodeDracoFile(buffer, callback, attributeIDs, attributeTypes, vertexColorSpace, onError = () => {}) {
    try {
      const here = path.dirname(fileURLToPath(import.meta.url));
      const dir = path.join(here, 'node_modules/three/examples/jsm/libs/draco/gltf');
      if (!this.decoderModule) {
        const js = fs.readFileSync(path.join(dir, 'draco_wasm_wrapper.js'), 'utf8');
        const wasmBinary = fs.readFileSync(path.join(dir, 'draco_decoder.wasm'));
        // The wrapper is a CommonJS script: give it require, module and __dirname.
        const factory = new Function('module', 'exports', 'require', '__dirname', js + '\nreturn DracoDecoderModule;')(
          { exports: {} }, {}, createRequire(import.meta.url), dir);
        this.decoderModule = await factory({ wasmBinary });
      }
      const geometry = decodeWithModule(this.decoderModule, buffer, attributeIDs, attributeTypes);
      for (const a of geometry.attributes) a.vertexColorSpace = vertexColorSpace;
      callback(this._createGeometry(geometry));
    } catch (e) {
      onError(e);
    }
  }
}

function decodeWithModule(draco, buffer, attributeIDs, attributeTypes) {
  const decoder = new draco.Decoder();
  const array = new Int8Array(buffer);
  const geometryType = decoder.GetEncodedGeometryType(array);
  if (geometryType !== draco.TRIANGULAR_MESH) throw new Error('not a Draco mesh');
  const mesh = new draco.Mesh();
  const status = decoder.DecodeArrayToMesh(array, array.byteLength, mesh);
  if (!status.ok() || mesh.ptr === 0) throw new Error('Draco decoding failed: ' + status.error_msg());
  const geometry = { index: null, attributes: [] };
  for (const name in attributeIDs) {
    const attribute = decoder.GetAttributeByUniqueId(mesh, attributeIDs[name]);
    const numComponents = attribute.num_components();
    const numPoints = mesh.num_points();
    const numValues = numPoints * numComponents;
    const byteLength = numValues * Float32Array.BYTES_PER_ELEMENT;
    const ptr = draco._malloc(byteLength);
    decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, draco.DT_FLOAT32, byteLength, ptr);
    const array32 = new Float32Array(draco.HEAPF32.buffer, ptr, numValues).slice();
    draco._free(ptr);
    geometry.attributes.push({ name, array: array32, itemSize: numComponents });
  }
  const numFaces = mesh.num_faces();
  const numIndices = numFaces * 3;
  const byteLength = numIndices * 4;
  const ptr = draco._malloc(byteLength);
  decoder.GetTrianglesUInt32Array(mesh, byteLength, ptr);
  geometry.index = { array: new Uint32Array(draco.HEAPF32.buffer, ptr, numIndices).slice(), itemSize: 1 };
  draco._free(ptr);
  draco.destroy(mesh);
  draco.destroy(decoder);
  return geometry;
}

// --materials t1,t2: at each time, every material's colour, opacity and emissive colour (three.js
// keeps them in linear light) with every animation playing. KHR_animation_pointer, which
// GLTFLoader does not read itself, through Needle's GLTFLoader plugin (what a three.js viewer
// adds to play such files).
const materialTimes = (() => {
  const i = args.indexOf('--materials');
  return i >= 0 ? args[i + 1].split(',').map(Number) : [];
})();

const data = fs.readFileSync(file);
const loader = new GLTFLoader();
if (materialTimes.length) {
  const { GLTFAnimationPointerExtension } = await import('@needle-tools/three-animation-pointer');
  loader.register((parser) => new GLTFAnimationPointerExtension(parser));
}
// Node has no DOM to decode images into: textures become empty THREE.Texture objects (their
// bytes are checked by the validator instead).
loader.register((parser) => {
  parser.loadTextureImage = async () => new THREE.Texture();
  return { name: 'node_textures' };
});
loader.setDRACOLoader(new NodeDracoLoader());
loader.setMeshoptDecoder(MeshoptDecoder);
await MeshoptDecoder.ready;
const gltf = await new Promise((resolve, reject) =>
  loader.parse(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), '', resolve, reject));

const out = { meshes: [], animations: [], samples: [] };
const morphMeshes = [];
gltf.scene.traverse((o) => {
  if (!o.isMesh && !o.isLine && !o.isPoints) return;
  const g = o.geometry;
  const m = {
    name: o.name,
    kind: o.isMesh ? 'mesh' : o.isLine ? 'line' : 'points',
    vertices: g.attributes.position.count,
    morphTargets: g.morphAttributes.position ? g.morphAttributes.position.length : 0,
    targetNames: o.morphTargetDictionary ? Object.keys(o.morphTargetDictionary).sort((a, b) => o.morphTargetDictionary[a] - o.morphTargetDictionary[b]) : [],
  };
  if (withPositions) {
    m.position = Array.from(g.attributes.position.array);
    if (g.attributes.normal) m.normal = Array.from(g.attributes.normal.array);
    if (g.morphAttributes.position) m.morphPosition = g.morphAttributes.position.map((a) => Array.from(a.array));
  }
  out.meshes.push(m);
  if (o.morphTargetInfluences) morphMeshes.push(o);
});
for (const clip of gltf.animations) {
  out.animations.push({
    name: clip.name,
    duration: clip.duration,
    tracks: clip.tracks.map((t) => ({ name: t.name, keys: t.times.length })),
  });
}
if (gltf.animations.length && times.length) {
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(gltf.animations[0]);
  // Play once and hold the last frame, so that sampling at the very end gives the end.
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  for (const t of times) {
    mixer.setTime(t);
    const s = { time: t, weights: morphMeshes.length ? Array.from(morphMeshes[0].morphTargetInfluences) : [], nodes: {} };
    gltf.scene.traverse((o) => {
      if (o.name) s.nodes[o.name] = { position: o.position.toArray(), quaternion: o.quaternion.toArray(), scale: o.scale.toArray() };
    });
    out.samples.push(s);
  }
}
// A mixer playing the clips (all, or only clip `only`) once each, holding their last frames.
function playClips(only = -1) {
  const mixer = new THREE.AnimationMixer(gltf.scene);
  for (const [index, clip] of gltf.animations.entries()) {
    if (only >= 0 && index !== only) continue;
    const a = mixer.clipAction(clip);
    a.setLoop(THREE.LoopOnce, 1);
    a.clampWhenFinished = true;
    a.play();
  }
  return mixer;
}
if (materialTimes.length) {
  const mixer = playClips();
  out.materials = [];
  for (const t of materialTimes) {
    mixer.setTime(t);
    const frame = { time: t, materials: [] };
    const seen = new Set();
    gltf.scene.traverse((o) => {
      if (!o.isMesh) return;
      for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
        if (seen.has(m.uuid)) continue;
        seen.add(m.uuid);
        frame.materials.push({ name: m.name, color: m.color.toArray(), opacity: m.opacity, emissive: m.emissive ? m.emissive.toArray() : null });
      }
    });
    out.materials.push(frame);
  }
}
if (worldTimes.length) {
  const mixer = playClips(onlyClip);
  out.world = [];
  for (const t of worldTimes) {
    mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    const frame = { time: t, meshes: {}, ordered: [] };
    gltf.scene.traverse((o) => {
      if (!o.isMesh) return;
      const g = o.geometry;
      const pos = g.attributes.position;
      const morphs = g.morphAttributes.position || [];
      const infl = o.morphTargetInfluences || [];
      const relative = g.morphTargetsRelative;
      const v = new THREE.Vector3();
      const arr = [];
      for (let i = 0; i < pos.count; i++) {
        v.fromBufferAttribute(pos, i);
        for (let k = 0; k < morphs.length; k++) {
          if (!infl[k]) continue;
          const m = morphs[k];
          if (relative) {
            v.x += infl[k] * m.getX(i);
            v.y += infl[k] * m.getY(i);
            v.z += infl[k] * m.getZ(i);
          } else {
            v.x += infl[k] * (m.getX(i) - pos.getX(i));
            v.y += infl[k] * (m.getY(i) - pos.getY(i));
            v.z += infl[k] * (m.getZ(i) - pos.getZ(i));
          }
        }
        v.applyMatrix4(o.matrixWorld);
        arr.push(v.x, v.y, v.z);
      }
      frame.meshes[o.name || 'mesh'] = arr;
      frame.ordered.push(arr);
      if (withTriangles && o.isMesh) {
        frame.triangles = frame.triangles || [];
        frame.triangleNormals = frame.triangleNormals || [];
        const nm = new THREE.Matrix3().getNormalMatrix(o.matrixWorld);
        const nrm = g.attributes.normal;
        const n = new THREE.Vector3();
        const count = g.index ? g.index.count : pos.count;
        // A mirroring transform makes three.js take clockwise triangles as front-facing (glTF 2.0
        // section 3.7.4): written in the turn that faces the viewer, counter-clockwise.
        const mirrored = o.matrixWorld.determinant() < 0;
        const a = new THREE.Vector3(), b = new THREE.Vector3(), c3 = new THREE.Vector3();
        for (let c = 0; c < count; c++) {
          const corner = mirrored ? c - (c % 3) + [0, 2, 1][c % 3] : c;
          const i = g.index ? g.index.getX(corner) : corner;
          frame.triangles.push(arr[3 * i], arr[3 * i + 1], arr[3 * i + 2]);
          if (nrm) {
            n.fromBufferAttribute(nrm, i).applyMatrix3(nm).normalize();
            frame.triangleNormals.push(n.x, n.y, n.z);
          } else if (c % 3 === 2) {
            // No NORMAL: the viewer shades the triangle flat (GLTFLoader sets flatShading), with
            // its own normal, the same at its three corners.
            const t = frame.triangles.length - 9;
            a.fromArray(frame.triangles, t);
            b.fromArray(frame.triangles, t + 3).sub(a);
            c3.fromArray(frame.triangles, t + 6).sub(a);
            n.crossVectors(b, c3).normalize();
            for (let k = 0; k < 3; k++) frame.triangleNormals.push(n.x, n.y, n.z);
          }
        }
      }
    });
    out.world.push(frame);
  }
}
console.log(JSON.stringify(out));
