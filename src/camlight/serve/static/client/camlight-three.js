// camlight-three: a three.js scene lit live by `camlight serve` (https://github.com/camlight).
//
//   import * as THREE from 'three';
//   import { CamlightLighting } from 'camlight-three';   // or http://HOST:8765/client/camlight-three.js
//   const lighting = new CamlightLighting({ scene, renderer, server: '127.0.0.1:8765' });
//
// The one wiring (energy-correct: every part of the light is counted once):
//   - a THREE.LightProbe carries the diffuse light: the estimate's radiance SH, which three.js
//     takes as they are (camlight's `sh_radiance` is in three.js's basis, order and axes);
//   - scene.environment carries the reflections only: the streamed glossy map (lat-long in the
//     `three` preset's orientation) through a PMREMGenerator. Importing this module makes
//     three.js's physical materials take no diffuse light from scene.environment (the probe
//     already gives it); a material with `defines: { CAMLIGHT_ENVIRONMENT_IRRADIANCE: '' }`
//     keeps three.js's own behaviour;
//   - with `directional: true`, a THREE.DirectionalLight carries the dominant light, and that
//     light is taken out of the other two first: its SH out of the probe, its glossy lobe out
//     of the environment. It then casts shadows and sharp highlights without adding energy.
// Smoothing: an exponential moving average of the SH and the light with a half-life
// (`smoothing`, seconds; the server smooths too, `camlight serve --smooth`).
// The connection: /ws with the token (`?token=`), subscribed at `rate` estimates a second,
// reconnected after a drop (1 s, doubling to 10 s).
import * as THREE from 'three';

export const VERSION = '0.1.0';

// three.js adds the environment's irradiance to the diffuse light in lights_fragment_maps:
// left out (once, for the whole page) unless a material asks for it by its define
const IRRADIANCE_LINE = 'iblIrradiance += getIBLIrradiance( geometryNormal );';
if (THREE.ShaderChunk.lights_fragment_maps.includes(IRRADIANCE_LINE)) {
  THREE.ShaderChunk.lights_fragment_maps = THREE.ShaderChunk.lights_fragment_maps.replace(
    IRRADIANCE_LINE,
    `#ifdef CAMLIGHT_ENVIRONMENT_IRRADIANCE\n\t${IRRADIANCE_LINE}\n#endif`);
}

// the real SH basis of three.js's SphericalHarmonics3 (and camlight's), at a unit direction
function shBasis(d) {
  const [x, y, z] = d;
  return [0.282095, 0.488603 * y, 0.488603 * z, 0.488603 * x, 1.092548 * x * y,
    1.092548 * y * z, 0.315392 * (3 * z * z - 1), 1.092548 * x * z, 0.546274 * (x * x - y * y)];
}

// float16 -> float32, once for all 65536 codes
const HALF = new Float32Array(65536);
for (let u = 0; u < 65536; u++) {
  const s = u >> 15 ? -1 : 1, e = (u >> 10) & 31, m = u & 1023;
  HALF[u] = s * (e === 0 ? m / 1024 * 2 ** -14 : e === 31 ? 65504 : (1 + m / 1024) * 2 ** (e - 15));
}

// the world direction of pixel (i, j) (rows top first) of a lat-long in the `three` preset:
// three.js's equirectUv, u = atan2(z, x) / 2 pi + 0.5, v = asin(y) / pi + 0.5 from the bottom
function threeLatlongDirection(i, j, h, w) {
  const phi = 2 * Math.PI * ((j + 0.5) / w - 0.5);
  const e = Math.PI * (0.5 - (i + 0.5) / h);
  return [Math.cos(e) * Math.cos(phi), Math.sin(e), Math.cos(e) * Math.sin(phi)];
}

export class CamlightLighting {
  /**
   * @param {object} options
   * @param {THREE.Scene} options.scene - the scene to light (the probe and light are added).
   * @param {THREE.WebGLRenderer} [options.renderer] - for the PMREM environment; without it,
   *   only the probe (and light) are kept.
   * @param {string} [options.server] - 'host:port' or a ws:// / wss:// URL (default: this page's host).
   * @param {string} [options.token] - the server's token, if it has one.
   * @param {boolean} [options.directional=false] - the dominant light as a DirectionalLight.
   * @param {number} [options.smoothing=0] - half-life in seconds of the client-side smoothing.
   * @param {number} [options.rate=30] - estimates a second asked of the server.
   * @param {number} [options.environmentSize=64] - rows of the glossy lat-long streamed.
   * @param {number} [options.environmentRate=1] - PMREM updates a second at most.
   * @param {boolean} [options.connect=true] - connect at once.
   */
  constructor(options = {}) {
    this.scene = options.scene;
    this.renderer = options.renderer || null;
    this.server = options.server || (typeof location !== 'undefined' ? location.host : '127.0.0.1:8765');
    this.token = options.token || null;
    this.smoothing = options.smoothing || 0;
    this.rate = options.rate || 30;
    this.environmentSize = options.environmentSize || 64;
    this.environmentRate = options.environmentRate || 1;
    this.probe = new THREE.LightProbe();
    this.light = options.directional ? new THREE.DirectionalLight(0xffffff, 0) : null;
    if (this.scene) {
      this.scene.add(this.probe);
      if (this.light) { this.scene.add(this.light); this.scene.add(this.light.target); }
    }
    this.pmrem = this.renderer ? new THREE.PMREMGenerator(this.renderer) : null;
    this.environment = null;  // the PMREM render target's texture
    this.estimate = null;     // the newest estimate message, as the server sent it
    this.estimates = 0;
    this.environments = 0;
    this.onEstimate = options.onEstimate || null;
    this._sh = null;
    this._light = null;       // {direction, rgb} smoothed
    this._lastTime = null;
    this._lastEnv = -Infinity;
    this._pending = null;
    this._closed = false;
    this._retry = 1000;
    this._ws = null;
    if (options.connect !== false) this.connect();
  }

  /** The WebSocket URL: ws://server/ws, with the token. */
  get url() {
    let base = this.server;
    if (!/^wss?:\/\//.test(base)) {
      const secure = typeof location !== 'undefined' && location.protocol === 'https:';
      base = `${secure ? 'wss' : 'ws'}://${base}`;
    }
    base = base.replace(/\/+$/, '');
    if (!base.endsWith('/ws')) base += '/ws';
    return this.token ? `${base}?token=${encodeURIComponent(this.token)}` : base;
  }

  connect() {
    this._closed = false;
    const ws = this._ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => {
      this._retry = 1000;
      const maps = this.pmrem ? { map: 'glossy', layout: 'latlong', size: this.environmentSize, for: 'three' } : null;
      ws.send(JSON.stringify({ type: 'subscribe', rate: this.rate, maps }));
    };
    ws.onmessage = (ev) => this._message(ev.data);
    ws.onclose = () => {
      if (this._closed) return;
      setTimeout(() => { if (!this._closed) this.connect(); }, this._retry);
      this._retry = Math.min(this._retry * 2, 10000);
    };
  }

  /** Stop: close the connection (no reconnection) and free the environment. */
  dispose() {
    this._closed = true;
    if (this._ws) this._ws.close();
    if (this.environment) this.environment.dispose();
    if (this.pmrem) this.pmrem.dispose();
    if (this.scene) {
      this.scene.remove(this.probe);
      if (this.light) this.scene.remove(this.light);
      if (this.scene.environment === this.environment) this.scene.environment = null;
    }
  }

  _message(data) {
    if (typeof data !== 'string') {
      const header = this._pending;
      this._pending = null;
      if (header && header.map === 'glossy') this.setGlossyMap(header, data);
      return;
    }
    const msg = JSON.parse(data);
    if (msg.type === 'maps') { this._pending = msg; return; }
    if (!msg.sh_radiance) return;
    this.setEstimate(msg);
  }

  _blend(now) {
    // the weight of the new value: 1 - 2^(-dt / half-life)
    if (!this.smoothing || this._lastTime === null) return 1;
    return 1 - Math.pow(2, -Math.max(0, now - this._lastTime) / this.smoothing);
  }

  /** Apply an estimate (the /ws JSON): SH into the probe, the dominant light into the light. */
  setEstimate(msg, now = performance.now() / 1000) {
    const k = this._blend(now);
    this._lastTime = now;
    const sh = msg.sh_radiance.flat();
    this._sh = this._sh ? this._sh.map((v, i) => v + k * (sh[i] - v)) : sh.slice();
    const dl = msg.dominant_light;
    if (dl) {
      const d = new THREE.Vector3(...dl.direction).normalize();
      if (this._light) {
        const old = this._light;
        old.direction.lerp(d, k).normalize();
        old.rgb = old.rgb.map((v, i) => v + k * (dl.rgb[i] - v));
      } else {
        this._light = { direction: d, rgb: dl.rgb.slice() };
      }
    }
    const coefficients = this._sh.slice();
    if (this.light && this._light) {
      // the light's own SH (radiance of a distant source of irradiance E: E Y_lm(d)) leaves
      // the probe, so that probe + light is the estimate's diffuse light
      const { direction, rgb } = this._light;
      const y = shBasis([direction.x, direction.y, direction.z]);
      for (let l = 0; l < 9; l++) for (let c = 0; c < 3; c++) coefficients[3 * l + c] -= rgb[c] * y[l];
      const peak = Math.max(...rgb, 1e-12);
      this.light.color.setRGB(rgb[0] / peak, rgb[1] / peak, rgb[2] / peak, THREE.LinearSRGBColorSpace);
      this.light.intensity = peak;  // three.js: irradiance in the map's units (1 unit per lux)
      this.light.position.copy(direction);
      this.light.target.position.set(0, 0, 0);
    }
    this.probe.sh.fromArray(coefficients);
    this.estimate = msg;
    this.estimates += 1;
    if (this.onEstimate) this.onEstimate(msg, this);
  }

  /** Apply a glossy lat-long map ({"type": "maps"} header, float16 RGB rows top first) as the
   * PMREM environment; at most `environmentRate` a second. */
  setGlossyMap(header, buffer, { force = false } = {}) {
    if (!this.pmrem) return;
    const now = performance.now();
    if (!force && now - this._lastEnv < 1000 / this.environmentRate) return;
    this._lastEnv = now;
    const [h, w] = header.shape;
    const f16 = new Uint16Array(buffer);
    const rgba = new Float32Array(4 * w * h);
    const light = this.light && this._light ? this._light : null;
    const s = header.glossy_exponent || 32;
    const norm = (s + 1) / (2 * Math.PI);
    for (let i = 0; i < h; i++) {
      const row = (h - 1 - i) * w;  // GL textures: the bottom row first
      for (let j = 0; j < w; j++) {
        const src = 3 * (i * w + j), dst = 4 * (row + j);
        let lobe = 0;
        if (light) {  // the light's glossy lobe leaves the reflections (the light gives them)
          const d = threeLatlongDirection(i, j, h, w);
          const c = d[0] * light.direction.x + d[1] * light.direction.y + d[2] * light.direction.z;
          lobe = c > 0 ? norm * Math.pow(c, s) : 0;
        }
        for (let c = 0; c < 3; c++) {
          const v = HALF[f16[src + c]] - (light ? light.rgb[c] * lobe : 0);
          rgba[dst + c] = Math.max(0, v);
        }
        rgba[dst + 3] = 1;
      }
    }
    const tex = new THREE.DataTexture(rgba, w, h, THREE.RGBAFormat, THREE.FloatType);
    tex.mapping = THREE.EquirectangularReflectionMapping;
    tex.colorSpace = THREE.LinearSRGBColorSpace;
    tex.magFilter = THREE.LinearFilter;
    tex.minFilter = THREE.LinearFilter;
    tex.needsUpdate = true;
    const target = this.pmrem.fromEquirectangular(tex);
    tex.dispose();
    const old = this.environment;
    this.environment = target;
    if (this.scene) this.scene.environment = target.texture;
    if (old) old.dispose();
    this.environments += 1;
  }
}

export default CamlightLighting;
