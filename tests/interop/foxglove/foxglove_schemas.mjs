// Checks of JSON messages against the Foxglove schemas (the JSON Schemas of foxglove/schemas,
// schemas/jsonschema/*.json, as shipped in @foxglove/schemas 2.1.0: field names, enum values,
// base64 `data`). Shared by ws_client.mjs and mcap_check.mjs.
//
//   validateMessage(schemaName, value, { strict }) -> list of problems ([] when valid)
//
// schemaName is the channel's schema name, "foxglove.PointCloud" or "PointCloud". Checked:
//   FrameTransforms / FrameTransform: timestamp {sec, nsec}, parent_frame_id, child_frame_id,
//     translation {x,y,z}, rotation {x,y,z,w};
//   PointCloud: timestamp, frame_id, pose, point_stride, fields {name, offset, type 1..8} that
//     fit inside point_stride, `data` base64 whose byte length is a multiple of point_stride;
//   SceneUpdate: deletions [{timestamp, type 0|1, id}], entities [{id, frame_id, timestamp, ...}]
//     and the cubes, spheres and lines given in them;
//   RawImage: width, height, step, encoding, `data` base64 of step * height bytes (nv12:
//     step * height * 3/2), step >= width * bytes per pixel;
//   any other name: a JSON object.
// Fields that are present are type-checked. With strict, every field the official schema lists
// as required must be present (SceneEntity then needs all its primitive arrays, lifetime,
// frame_locked and metadata).

const NUMERIC_TYPE_SIZE = { 1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 8: 8 }; // foxglove.NumericType

// Bytes per pixel of RawImage encodings (the `data` description of RawImage.json).
const RAW_IMAGE_BPP = {
  yuv422: 2, uyvy: 2, yuv422_yuy2: 2, yuyv: 2,
  rgb8: 3, rgba8: 4, bgr8: 3, '8UC3': 3, bgra8: 4,
  '32FC1': 4,
  bayer_rggb8: 1, bayer_bggr8: 1, bayer_gbrg8: 1, bayer_grbg8: 1,
  mono8: 1, '8UC1': 1, mono16: 2, '16UC1': 2,
  nv12: 1,
};

const REQUIRED = {
  FrameTransform: ['timestamp', 'parent_frame_id', 'child_frame_id', 'translation', 'rotation'],
  PointCloud: ['timestamp', 'frame_id', 'pose', 'point_stride', 'fields', 'data'],
  PackedElementField: ['name', 'offset', 'type'],
  RawImage: ['timestamp', 'frame_id', 'width', 'height', 'encoding', 'step', 'data'],
  SceneEntityDeletion: ['timestamp', 'type', 'id'],
  SceneEntity: ['timestamp', 'frame_id', 'id', 'lifetime', 'frame_locked', 'metadata', 'arrows', 'cubes',
    'spheres', 'cylinders', 'lines', 'triangles', 'texts', 'models'],
  CubePrimitive: ['pose', 'size', 'color'],
  SpherePrimitive: ['pose', 'size', 'color'],
  LinePrimitive: ['type', 'pose', 'thickness', 'scale_invariant', 'points', 'color', 'colors', 'indices'],
};

const BASE64 = /^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/]{2}==|[A-Za-z0-9+/]{3}=)?$/;

class Checker {
  constructor(strict) { this.strict = strict; this.problems = []; }
  bad(path, what) { if (this.problems.length < 20) this.problems.push(`${path}: ${what}`); }
  isObject(v) { return v !== null && typeof v === 'object' && !Array.isArray(v); }

  object(v, path) {
    if (!this.isObject(v)) { this.bad(path, `expected an object, got ${kind(v)}`); return false; }
    return true;
  }
  required(v, keys, path, always = []) {
    for (const k of this.strict ? keys : always) if (!(k in v)) this.bad(path, `missing required field "${k}"`);
  }
  string(v, path) { if (typeof v !== 'string') this.bad(path, `expected a string, got ${kind(v)}`); }
  bool(v, path) { if (typeof v !== 'boolean') this.bad(path, `expected a boolean, got ${kind(v)}`); }
  number(v, path) {
    if (typeof v !== 'number' || !Number.isFinite(v)) this.bad(path, `expected a finite number, got ${kind(v)}`);
  }
  integer(v, path, min = -Infinity, max = Infinity) {
    if (!Number.isInteger(v)) this.bad(path, `expected an integer, got ${kind(v)}`);
    else if (v < min || v > max) this.bad(path, `${v} outside [${min}, ${max}]`);
  }
  array(v, path) {
    if (!Array.isArray(v)) { this.bad(path, `expected an array, got ${kind(v)}`); return false; }
    return true;
  }
  // Present fields are checked; `need` fields must be present in any mode.
  fields(v, path, spec, need = []) {
    for (const k of need) if (!(k in v)) this.bad(path, `missing required field "${k}"`);
    for (const [k, check] of Object.entries(spec)) if (k in v) check(v[k], `${path}.${k}`);
  }

  time(v, path) { // foxglove time: {sec >= 0, nsec in [0, 1e9)}
    if (!this.object(v, path)) return;
    this.fields(v, path, {
      sec: (x, p) => this.integer(x, p, 0),
      nsec: (x, p) => this.integer(x, p, 0, 999999999),
    }, ['sec', 'nsec']);
  }
  duration(v, path) {
    if (!this.object(v, path)) return;
    this.fields(v, path, {
      sec: (x, p) => this.integer(x, p),
      nsec: (x, p) => this.integer(x, p, 0, 999999999),
    }, ['sec', 'nsec']);
  }
  xyz(v, path, keys = ['x', 'y', 'z']) {
    if (!this.object(v, path)) return;
    const spec = {};
    for (const k of keys) spec[k] = (x, p) => this.number(x, p);
    this.fields(v, path, spec, keys);
  }
  quaternion(v, path) { this.xyz(v, path, ['x', 'y', 'z', 'w']); }
  color(v, path) { this.xyz(v, path, ['r', 'g', 'b', 'a']); }
  pose(v, path) {
    if (!this.object(v, path)) return;
    this.fields(v, path, {
      position: (x, p) => this.xyz(x, p),
      orientation: (x, p) => this.quaternion(x, p),
    }, ['position', 'orientation']);
  }
  base64(v, path) {
    if (typeof v !== 'string') { this.bad(path, `expected a base64 string, got ${kind(v)}`); return undefined; }
    if (!BASE64.test(v)) { this.bad(path, 'not canonical base64 (RFC 4648, padded, no line breaks)'); return undefined; }
    return Buffer.from(v, 'base64');
  }

  frameTransform(v, path) {
    if (!this.object(v, path)) return;
    this.fields(v, path, {
      timestamp: (x, p) => this.time(x, p),
      parent_frame_id: (x, p) => this.string(x, p),
      child_frame_id: (x, p) => this.string(x, p),
      translation: (x, p) => this.xyz(x, p),
      rotation: (x, p) => this.quaternion(x, p),
    }, REQUIRED.FrameTransform);
  }
  frameTransforms(v, path) {
    if (!this.object(v, path)) return;
    this.fields(v, path, {}, ['transforms']);
    if ('transforms' in v && this.array(v.transforms, `${path}.transforms`))
      v.transforms.forEach((t, i) => this.frameTransform(t, `${path}.transforms[${i}]`));
  }

  pointCloud(v, path) {
    if (!this.object(v, path)) return;
    this.required(v, REQUIRED.PointCloud, path, ['point_stride', 'fields', 'data']);
    this.fields(v, path, {
      timestamp: (x, p) => this.time(x, p),
      frame_id: (x, p) => this.string(x, p),
      pose: (x, p) => this.pose(x, p),
      point_stride: (x, p) => this.integer(x, p, 1),
    });
    const stride = Number.isInteger(v.point_stride) && v.point_stride > 0 ? v.point_stride : undefined;
    if ('fields' in v && this.array(v.fields, `${path}.fields`)) {
      v.fields.forEach((f, i) => {
        const fp = `${path}.fields[${i}]`;
        if (!this.object(f, fp)) return;
        this.fields(f, fp, {
          name: (x, p) => this.string(x, p),
          offset: (x, p) => this.integer(x, p, 0),
          type: (x, p) => this.integer(x, p, 0, 8),
        }, REQUIRED.PackedElementField);
        const size = NUMERIC_TYPE_SIZE[f.type];
        if (f.type === 0) this.bad(`${fp}.type`, 'UNKNOWN (0) numeric type');
        if (size && stride && Number.isInteger(f.offset) && f.offset + size > stride)
          this.bad(fp, `offset ${f.offset} + size ${size} exceeds point_stride ${stride}`);
      });
    }
    if ('data' in v) {
      const bytes = this.base64(v.data, `${path}.data`);
      if (bytes && stride && bytes.byteLength % stride !== 0)
        this.bad(`${path}.data`, `${bytes.byteLength} bytes is not a multiple of point_stride ${stride}`);
    }
  }

  rawImage(v, path) {
    if (!this.object(v, path)) return;
    this.required(v, REQUIRED.RawImage, path, ['width', 'height', 'encoding', 'step', 'data']);
    this.fields(v, path, {
      timestamp: (x, p) => this.time(x, p),
      frame_id: (x, p) => this.string(x, p),
      width: (x, p) => this.integer(x, p, 0),
      height: (x, p) => this.integer(x, p, 0),
      encoding: (x, p) => this.string(x, p),
      step: (x, p) => this.integer(x, p, 0),
    });
    const bpp = RAW_IMAGE_BPP[v.encoding];
    if (typeof v.encoding === 'string' && bpp === undefined) this.bad(`${path}.encoding`, `unknown encoding "${v.encoding}"`);
    const bytes = 'data' in v ? this.base64(v.data, `${path}.data`) : undefined;
    const { width, height, step } = v;
    if (!bpp || !bytes || ![width, height, step].every(Number.isInteger)) return;
    if (step < width * bpp) this.bad(`${path}.step`, `${step} < width ${width} * ${bpp} bytes per pixel (${v.encoding})`);
    const expected = v.encoding === 'nv12' ? (step * height * 3) / 2 : step * height;
    if (bytes.byteLength !== expected)
      this.bad(`${path}.data`, `${bytes.byteLength} bytes, expected ${expected} (step ${step} * height ${height}${v.encoding === 'nv12' ? ' * 3/2' : ''})`);
  }

  primitive(v, path, name) {
    if (!this.object(v, path)) return;
    const spec = {
      pose: (x, p) => this.pose(x, p),
      color: (x, p) => this.color(x, p),
    };
    if (name === 'LinePrimitive') {
      Object.assign(spec, {
        type: (x, p) => this.integer(x, p, 0, 2), // LINE_STRIP 0, LINE_LOOP 1, LINE_LIST 2
        thickness: (x, p) => this.number(x, p),
        scale_invariant: (x, p) => this.bool(x, p),
        points: (x, p) => { if (this.array(x, p)) x.forEach((q, i) => this.xyz(q, `${p}[${i}]`)); },
        colors: (x, p) => { if (this.array(x, p)) x.forEach((q, i) => this.color(q, `${p}[${i}]`)); },
        indices: (x, p) => { if (this.array(x, p)) x.forEach((q, i) => this.integer(q, `${p}[${i}]`, 0)); },
      });
    } else {
      spec.size = (x, p) => this.xyz(x, p);
    }
    this.required(v, REQUIRED[name], path, name === 'LinePrimitive' ? ['points'] : []);
    this.fields(v, path, spec);
    if (name === 'LinePrimitive' && Array.isArray(v.colors) && v.colors.length > 0 && Array.isArray(v.points) &&
        v.colors.length !== v.points.length)
      this.bad(`${path}.colors`, `${v.colors.length} colors for ${v.points.length} points (non-empty colors must match)`);
  }
  sceneEntity(v, path) {
    if (!this.object(v, path)) return;
    this.required(v, REQUIRED.SceneEntity, path, ['id', 'frame_id', 'timestamp']);
    const list = (name) => (x, p) => { if (this.array(x, p)) x.forEach((q, i) => this.primitive(q, `${p}[${i}]`, name)); };
    const anyList = (x, p) => { if (this.array(x, p)) x.forEach((q, i) => this.object(q, `${p}[${i}]`)); };
    this.fields(v, path, {
      timestamp: (x, p) => this.time(x, p),
      frame_id: (x, p) => this.string(x, p),
      id: (x, p) => this.string(x, p),
      lifetime: (x, p) => this.duration(x, p),
      frame_locked: (x, p) => this.bool(x, p),
      metadata: (x, p) => {
        if (this.array(x, p)) x.forEach((kv, i) => {
          if (this.object(kv, `${p}[${i}]`)) this.fields(kv, `${p}[${i}]`, {
            key: (y, q) => this.string(y, q), value: (y, q) => this.string(y, q),
          }, ['key', 'value']);
        });
      },
      cubes: list('CubePrimitive'),
      spheres: list('SpherePrimitive'),
      lines: list('LinePrimitive'),
      arrows: anyList, cylinders: anyList, triangles: anyList, texts: anyList, models: anyList,
    });
  }
  sceneUpdate(v, path) {
    if (!this.object(v, path)) return;
    this.fields(v, path, {}, ['deletions', 'entities']);
    if ('deletions' in v && this.array(v.deletions, `${path}.deletions`)) {
      v.deletions.forEach((d, i) => {
        const dp = `${path}.deletions[${i}]`;
        if (!this.object(d, dp)) return;
        this.required(d, REQUIRED.SceneEntityDeletion, dp, ['type']);
        this.fields(d, dp, {
          timestamp: (x, p) => this.time(x, p),
          type: (x, p) => this.integer(x, p, 0, 1), // MATCHING_ID 0, ALL 1
          id: (x, p) => this.string(x, p),
        });
        if (d.type === 0 && !('id' in d)) this.bad(dp, 'MATCHING_ID deletion without "id"');
      });
    }
    if ('entities' in v && this.array(v.entities, `${path}.entities`))
      v.entities.forEach((e, i) => this.sceneEntity(e, `${path}.entities[${i}]`));
  }
}

function kind(v) {
  if (v === null) return 'null';
  if (Array.isArray(v)) return 'an array';
  return typeof v;
}

/** The schema names checked beyond "is a JSON object" (without the "foxglove." prefix). */
export const KNOWN_SCHEMAS = ['FrameTransforms', 'FrameTransform', 'PointCloud', 'SceneUpdate', 'RawImage'];

export function bareSchemaName(schemaName) {
  return String(schemaName ?? '').replace(/^foxglove\./, '');
}

export function validateMessage(schemaName, value, { strict = false } = {}) {
  const c = new Checker(strict);
  switch (bareSchemaName(schemaName)) {
    case 'FrameTransforms': c.frameTransforms(value, '$'); break;
    case 'FrameTransform': c.frameTransform(value, '$'); break;
    case 'PointCloud': c.pointCloud(value, '$'); break;
    case 'SceneUpdate': c.sceneUpdate(value, '$'); break;
    case 'RawImage': c.rawImage(value, '$'); break;
    default: c.object(value, '$');
  }
  return c.problems;
}

/** Problems of a channel's schema text for message encoding "json" (Foxglove: a JSON Schema, "type": "object"). */
export function validateJsonSchemaText(text) {
  let schema;
  try {
    schema = JSON.parse(text);
  } catch (e) {
    return [`schema is not JSON: ${e.message}`];
  }
  if (schema === null || typeof schema !== 'object' || Array.isArray(schema)) return ['schema is not a JSON object'];
  if (schema.type !== 'object') return [`schema "type" is ${JSON.stringify(schema.type)}, Foxglove needs "object"`];
  return [];
}

/** JSON text in which BigInt values are written as exact integers. */
export function jsonWithBigInts(value) {
  const text = JSON.stringify(value, (_k, v) => (typeof v === 'bigint' ? `\u0000big:${v.toString()}` : v));
  return text.replace(/"\\u0000big:(-?\d+)"/g, '$1');
}
