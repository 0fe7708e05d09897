// The world: the map's buildings, the master's path, the slave's planned path and the last
// episodes' flown paths coloured by outcome. 3D with three.js and OrbitControls when the browser
// has WebGL; otherwise a top view (x-y) and a side view (x-z) on 2D canvases.
// Coordinates are map cells (planner/voxel_map.h), z up.
'use strict';

const PATH_COLOURS = {
  goal: 0x2e9d4f, collision: 0xd43d3d, timeout: 0xe59b1a, out_of_map: 0x8a56c9, other: 0x687083,
};
const MASTER_COLOUR = 0x1f6fd1;
const PLANNED_COLOUR = 0x8a8f99;

function hasWebGL() {
  try {
    const c = document.createElement('canvas');
    return !!(window.WebGLRenderingContext && (c.getContext('webgl') || c.getContext('experimental-webgl')));
  } catch (e) {
    return false;
  }
}

// The extent to frame: the map if known, else the paths' bounding box.
function extentOf(world, recent) {
  if (world) return {x0: -0.5, y0: -0.5, z0: -0.5, x1: world.nx - 0.5, y1: world.ny - 0.5, z1: world.nz - 0.5};
  const e = {x0: Infinity, y0: Infinity, z0: Infinity, x1: -Infinity, y1: -Infinity, z1: -Infinity};
  for (const ep of recent) {
    for (let i = 0; i + 2 < ep.path.length; i += 3) {
      e.x0 = Math.min(e.x0, ep.path[i]); e.x1 = Math.max(e.x1, ep.path[i]);
      e.y0 = Math.min(e.y0, ep.path[i + 1]); e.y1 = Math.max(e.y1, ep.path[i + 1]);
      e.z0 = Math.min(e.z0, ep.path[i + 2]); e.z1 = Math.max(e.z1, ep.path[i + 2]);
    }
  }
  if (!isFinite(e.x0)) return {x0: 0, y0: 0, z0: 0, x1: 10, y1: 10, z1: 5};
  return e;
}

// The latest episode that carries its scenario's paths (workers send the planned FM² path and
// the first master's path with every episode): its master path and planned path are drawn.
function latestScenario(recent) {
  for (let i = recent.length - 1; i >= 0; --i) {
    const ep = recent[i];
    if ((ep.planned_path && ep.planned_path.length >= 6) || (ep.master_path && ep.master_path.length >= 6)) return ep;
  }
  return null;
}

class WorldView {
  constructor(el, note) {
    this.el = el;
    this.note = note;
    this.world = null;
    this.recent = [];
    this.framedFor = null;
    if (hasWebGL()) this.init3d();
    else this.init2d();
  }

  init3d() {
    this.mode = '3d';
    this.renderer = new THREE.WebGLRenderer({antialias: true});
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0xeef1f5);
    this.el.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.1, 5000);
    this.camera.up.set(0, 0, 1);
    this.controls = new THREE.OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(0.5, -0.8, 1.5);
    this.scene.add(sun);
    this.content = new THREE.Group();
    this.scene.add(this.content);
    new ResizeObserver(() => this.resize()).observe(this.el);
    this.resize();
  }

  init2d() {
    this.mode = '2d';
    this.el.classList.add('flat');
    this.top = document.createElement('canvas');
    this.side = document.createElement('canvas');
    this.el.append(this.top, this.side);
    new ResizeObserver(() => this.draw2d()).observe(this.el);
  }

  resize() {
    const w = this.el.clientWidth, h = this.el.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    if (this.mode === '3d') this.renderer.render(this.scene, this.camera);
  }

  set(world, recent) {
    this.world = world;
    this.recent = recent || [];
    const n = this.recent.length;
    this.note.textContent = (world ? world.nx + '×' + world.ny + '×' + world.nz + ' cells, ' +
        world.buildings.length + ' buildings; ' : 'no map for this run (paths only); ') +
        n + ' recent episode' + (n === 1 ? '' : 's') +
        (latestScenario(this.recent) ? '; master and planned path: the latest episode\'s scenario' : '') +
        (this.mode === '2d' ? ' (no WebGL: top and side views)' : '');
    if (this.mode === '3d') this.build3d();
    else this.draw2d();
  }

  build3d() {
    this.scene.remove(this.content);
    this.content.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
    this.content = new THREE.Group();
    const w = this.world;
    const ext = extentOf(w, this.recent);
    const ground = new THREE.Mesh(
        new THREE.PlaneBufferGeometry(ext.x1 - ext.x0, ext.y1 - ext.y0),
        new THREE.MeshLambertMaterial({color: 0xdfe3ea}));
    ground.position.set((ext.x0 + ext.x1) / 2, (ext.y0 + ext.y1) / 2, ext.z0);
    this.content.add(ground);
    if (w && w.buildings.length) {
      const box = new THREE.BoxBufferGeometry(1, 1, 1);
      const mat = new THREE.MeshLambertMaterial({color: 0xa9b1bf});
      const mesh = new THREE.InstancedMesh(box, mat, w.buildings.length);
      const m = new THREE.Matrix4();
      w.buildings.forEach((b, i) => {
        m.makeScale(b[3] - b[0], b[4] - b[1], b[5] - b[2]);
        m.setPosition((b[0] + b[3]) / 2, (b[1] + b[4]) / 2, (b[2] + b[5]) / 2);
        mesh.setMatrixAt(i, m);
      });
      mesh.instanceMatrix.needsUpdate = true;
      this.content.add(mesh);
    }
    const line = (flat, colour, width) => {
      if (!flat || flat.length < 6) return;
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(flat, 3));
      this.content.add(new THREE.Line(g, new THREE.LineBasicMaterial({color: colour, linewidth: width})));
    };
    if (w) {
      (w.master_paths || []).forEach((p) => line(p, MASTER_COLOUR, 2));
      line(w.planned_path, PLANNED_COLOUR, 1);
    }
    const last = latestScenario(this.recent);
    if (last) {
      line(last.master_path, MASTER_COLOUR, 2);
      line(last.planned_path, PLANNED_COLOUR, 1);
    }
    this.recent.forEach((ep) => line(ep.path, PATH_COLOURS[ep.class] || PATH_COLOURS.other, 2));
    this.scene.add(this.content);
    // Frame the map once per world (the user's camera is kept afterwards).
    const frameKey = w ? w.nx + 'x' + w.ny + 'x' + w.nz : 'paths';
    if (this.framedFor !== frameKey) {
      this.framedFor = frameKey;
      const cx = (ext.x0 + ext.x1) / 2, cy = (ext.y0 + ext.y1) / 2;
      const size = Math.max(ext.x1 - ext.x0, ext.y1 - ext.y0, ext.z1 - ext.z0);
      this.controls.target.set(cx, cy, ext.z0);
      this.camera.position.set(cx + 0.2 * size, cy - 1.1 * size, ext.z0 + 0.9 * size);
      this.controls.update();
    }
    this.render();
  }

  draw2d() {
    if (this.mode !== '2d') return;
    const ext = extentOf(this.world, this.recent);
    const views = [
      {canvas: this.top, a: 0, b: 1, title: 'top (x-y)', lo: [ext.x0, ext.y0], hi: [ext.x1, ext.y1]},
      {canvas: this.side, a: 0, b: 2, title: 'side (x-z)', lo: [ext.x0, ext.z0], hi: [ext.x1, ext.z1]},
    ];
    for (const v of views) {
      const c = v.canvas;
      c.width = Math.max(1, c.clientWidth);
      c.height = Math.max(1, this.el.clientHeight);
      const g = c.getContext('2d');
      g.fillStyle = '#eef1f5';
      g.fillRect(0, 0, c.width, c.height);
      const s = Math.min((c.width - 20) / (v.hi[0] - v.lo[0]), (c.height - 30) / (v.hi[1] - v.lo[1]));
      const px = (u) => 10 + (u - v.lo[0]) * s;
      const py = (w) => c.height - 10 - (w - v.lo[1]) * s;
      g.fillStyle = '#a9b1bf';
      for (const b of (this.world ? this.world.buildings : [])) {
        const u0 = b[v.a], u1 = b[v.a + 3], w0 = b[v.b], w1 = b[v.b + 3];
        g.fillRect(px(u0), py(w1), (u1 - u0) * s, (w1 - w0) * s);
      }
      const stroke = (flat, colour, width) => {
        if (!flat || flat.length < 6) return;
        g.strokeStyle = '#' + colour.toString(16).padStart(6, '0');
        g.lineWidth = width;
        g.beginPath();
        for (let i = 0; i + 2 < flat.length; i += 3) {
          const x = px(flat[i + v.a]), y = py(flat[i + v.b]);
          if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
        }
        g.stroke();
      };
      if (this.world) {
        (this.world.master_paths || []).forEach((p) => stroke(p, MASTER_COLOUR, 2));
        stroke(this.world.planned_path, PLANNED_COLOUR, 1);
      }
      const last = latestScenario(this.recent);
      if (last) {
        stroke(last.master_path, MASTER_COLOUR, 2);
        stroke(last.planned_path, PLANNED_COLOUR, 1.5);
      }
      this.recent.forEach((ep) => stroke(ep.path, PATH_COLOURS[ep.class] || PATH_COLOURS.other, 1.5));
      g.fillStyle = '#687083';
      g.font = '12px system-ui, sans-serif';
      g.fillText(v.title, 10, 14);
    }
  }
}
