#!/usr/bin/env python3
"""Writes the malformed glTF fixtures next to this script (one defect per file) and the valid
minimal skinned model they are derived from (fuzz/corpus/gltf/minimal_skin.gltf, .glb).
Run by hand when the fixtures change: python3 tests/data/bad/gltf/make_bad_gltf.py"""
import base64, copy, json, os, struct

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, '..', '..', '..', '..', 'fuzz', 'corpus', 'gltf')

def f32(*v): return struct.pack('<%df' % len(v), *v)

def buffer_bytes(joints=(0, 1, 0, 0), nan_ibm=False):
    pos = f32(0, 0, 0, 1, 0, 0, 0, 2, 0)                                   # 36 @ 0
    jnt = bytes([0, 0, 0, 0, 0, 1, 0, 0]) + bytes(joints)                   # 12 @ 36
    wgt = f32(1, 0, 0, 0, 0.5, 0.5, 0, 0, 0.25, 0.75, 0, 0)                 # 48 @ 48
    ibm0 = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    ibm1 = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1]
    if nan_ibm: ibm1[13] = float('nan')
    ibm = f32(*ibm0) + f32(*ibm1)                                           # 128 @ 96
    times = f32(0.0, 1.0)                                                   # 8 @ 224
    rot = f32(0, 0, 0, 1, 0, 0, 0.38268343, 0.9238795)                      # 32 @ 232
    return pos + jnt + wgt + ibm + times + rot                              # 264

def model(buf):
    return {
        "asset": {"version": "2.0", "generator": "keyrig make_bad_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "mesh", "mesh": 0, "skin": 0},
            {"name": "root", "children": [2], "rotation": [0, 0, 0, 1]},
            {"name": "tip", "translation": [0, 1, 0]},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": 3}],
        "animations": [{"name": "bend",
                        "samplers": [{"input": 4, "output": 5, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "rotation"}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 2, 0]},
            {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 2, "type": "MAT4"},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
            {"bufferView": 5, "componentType": 5126, "count": 2, "type": "VEC4"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36, "target": 34962},
            {"buffer": 0, "byteOffset": 36, "byteLength": 12, "target": 34962},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48, "target": 34962},
            {"buffer": 0, "byteOffset": 96, "byteLength": 128},
            {"buffer": 0, "byteOffset": 224, "byteLength": 8},
            {"buffer": 0, "byteOffset": 232, "byteLength": 32},
        ],
        "buffers": [{"byteLength": len(buf),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
    }

def write_json(path, m):
    # Python spells infinity 'Infinity' (not JSON); 1e999 is valid JSON syntax that overflows.
    text = json.dumps(m, indent=1).replace('Infinity', '1e999')
    with open(path, 'w') as f: f.write(text + '\n')

def glb(m, buf):
    m = copy.deepcopy(m)
    del m["buffers"][0]["uri"]
    js = json.dumps(m, separators=(',', ':')).encode()
    js += b' ' * (-len(js) % 4)
    buf += b'\0' * (-len(buf) % 4)
    total = 12 + 8 + len(js) + 8 + len(buf)
    return (struct.pack('<III', 0x46546C67, 2, total) + struct.pack('<II', len(js), 0x4E4F534A) + js +
            struct.pack('<II', len(buf), 0x004E4942) + buf)

def main():
    buf = buffer_bytes()
    good = model(buf)
    os.makedirs(CORPUS, exist_ok=True)
    write_json(os.path.join(CORPUS, 'minimal_skin.gltf'), good)
    good_glb = glb(good, buf)
    open(os.path.join(CORPUS, 'minimal_skin.glb'), 'wb').write(good_glb)

    def bad(name, edit, b=buf):
        m = model(b)
        edit(m)
        write_json(os.path.join(HERE, name), m)

    # GLB container defects.
    open(os.path.join(HERE, 'truncated.glb'), 'wb').write(good_glb[: len(good_glb) // 2])
    wrong = bytearray(good_glb)
    wrong[8:12] = struct.pack('<I', len(good_glb) - 100)
    open(os.path.join(HERE, 'wrong_length.glb'), 'wb').write(bytes(wrong))
    # JSON-level defects, one per file.
    bad('accessor_out_of_range.gltf', lambda m: m["accessors"][2].update(count=4))
    bad('joints0_out_of_range.gltf', lambda m: None, buffer_bytes(joints=(5, 0, 0, 0)))
    bad('skin_joint_out_of_range.gltf', lambda m: m["skins"][0].update(joints=[1, 9]))
    bad('nan_translation.gltf', lambda m: m["nodes"][2].update(translation=[0, 1e999, 0]))
    bad('nan_inverse_bind_matrix.gltf', lambda m: None, buffer_bytes(nan_ibm=True))
    bad('ibm_count_mismatch.gltf', lambda m: m["accessors"][3].update(count=1))
    bad('non_uniform_joint_scale.gltf', lambda m: m["nodes"][2].update(scale=[1, 2, 1]))
    bad('joint_matrix_shear.gltf', lambda m: (m["nodes"][2].pop("translation"),
        m["nodes"][2].update(matrix=[1, 0, 0, 0, 0.6, 0.8, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1])))
    def between(m):
        m["nodes"][1]["children"] = [3]
        m["nodes"].append({"name": "not_a_joint", "children": [2]})
    bad('non_joint_between_joints.gltf', between)
    bad('no_skin.gltf', lambda m: (m.pop("skins"), m["nodes"][0].pop("skin")))
    open(os.path.join(HERE, 'not_json.gltf'), 'w').write('{"asset": {"version": "2.0"}, "nodes": [\n')

if __name__ == '__main__':
    main()
