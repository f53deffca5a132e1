# The Python bindings against values worked out by hand on the tiny face of conftest.py (four
# points, three expressions), the VRML97 spec and the paper's formulas (docs/animation.md).
import json
import math
import struct

import numpy as np
import pytest


def test_version(iface):
    major, minor, patch = (int(x) for x in iface.__version__.split("."))
    assert (major, minor, patch) >= (0, 1, 0)


def test_check_reports_located_errors(iface):
    # Line 2, column 27 is TRUE, where SFColor's second number belongs (counted by hand).
    diags = iface.check("#VRML V2.0 utf8\nMaterial { diffuseColor 1 TRUE 0 }\n", "bad.wrl")
    errors = [d for d in diags if d.severity == "error"]
    assert errors, diags
    assert (errors[0].file, errors[0].line, errors[0].col) == ("bad.wrl", 2, 27)
    assert str(errors[0]).startswith("bad.wrl:2:27: error: ")
    assert iface.check("#VRML V2.0 utf8\nGroup {}\n") == []


def test_parse_keeps_going_and_reports(iface):
    scene = iface.parse("#VRML V2.0 utf8\nGroup { children [ Shape {} ] }\nNoSuchNode {}\n", "x.wrl")
    assert not scene.ok
    assert scene.roots[0].type == "Group"
    assert any(d.line == 3 and d.col == 1 for d in scene.diagnostics)


def test_node_fields(iface):
    from conftest import face
    scene = iface.parse(face(), "c.wrl")
    coord = scene.find("FaceCoord")
    assert coord.type == "Coordinate"
    np.testing.assert_array_equal(coord["point"], [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
    ifs = scene.nodes("IndexedFaceSet")[0]
    np.testing.assert_array_equal(ifs["coordIndex"], [0, 1, 3, 2, -1])
    # Defaults from clause 6.23: creaseAngle 0, solid TRUE, ccw TRUE.
    assert ifs["creaseAngle"] == 0.0 and ifs["solid"] is True and ifs["ccw"] is True
    assert ifs["coord"].name == "FaceCoord"
    with pytest.raises(KeyError):
        ifs["coordIndx"]  # a misspelt field is an error, not an empty value
    assert "coordIndex" in ifs.fields and "set_coordIndex" not in ifs.fields


def test_walk_world_matrices(iface):
    # Clause 6.52: a child's world matrix is the parent's times its own. Outer: translation
    # (1, 2, 3); inner: scale 2. The local point (1, 0, 0) lands at (3, 2, 3).
    scene = iface.parse("""#VRML V2.0 utf8
Transform { translation 1 2 3 children [
  Shape { geometry Box {} }
  Transform { scale 2 2 2 children Shape { geometry Sphere {} } }
] }
""")
    items = scene.walk()
    assert [i["geometry"].type for i in items] == ["Box", "Sphere"]
    np.testing.assert_allclose(items[0]["world"] @ [1, 0, 0, 1], [2, 2, 3, 1])
    np.testing.assert_allclose(items[1]["world"] @ [1, 0, 0, 1], [3, 2, 3, 1])
    assert [a.type for a in items[1]["ancestors"]] == ["Transform", "Transform"]


def test_rig_extract_and_offsets(iface, tiny_rig):
    assert tiny_rig.expression_names == ["jaw", "brow", "turn"]
    assert tiny_rig.mesh_keys == ["FaceCoord"]
    idx, off = tiny_rig.offsets("jaw")
    np.testing.assert_array_equal(idx, [0])
    np.testing.assert_allclose(off, [[0, -0.5, 0]])
    idx, off = tiny_rig.offsets("brow")
    np.testing.assert_array_equal(idx, [2, 3])
    np.testing.assert_allclose(off, [[0, 0.25, 0.1], [0, 0.25, 0]], atol=1e-7)
    assert len(tiny_rig.offsets("turn")[0]) == 0


def test_pose_by_hand(iface, tiny_rig):
    # Paper section 3: canonical + sum of weight * offset; a rotation's angle scales with its weight.
    p = tiny_rig.pose({"jaw": 0.5, "brow": 2.0, "turn": -1.0})
    np.testing.assert_allclose(p["points"][0], [[0, -0.25, 0], [1, 0, 0], [0, 1.5, 0.2], [1, 1.5, 0]], atol=1e-6)
    axis, angle = p["rotations"][0][:3], p["rotations"][0][3]
    np.testing.assert_allclose(axis * angle, [0, -0.5, 0], atol=1e-6)
    # The array form, and fewer weights than expressions (the rest are 0).
    q = tiny_rig.pose(np.array([1.0], dtype=np.float32))
    np.testing.assert_allclose(q["points"][0][0], [0, -0.5, 0], atol=1e-7)
    np.testing.assert_allclose(q["rotations"][0][3], 0, atol=1e-7)
    with pytest.raises(iface.Error):
        tiny_rig.pose({"smile": 1})
    with pytest.raises(iface.Error):
        tiny_rig.pose(np.zeros(4))


def test_pose_vrml_parses_back(iface, tiny_rig):
    scene = iface.parse(tiny_rig.pose_vrml({"jaw": 1.0}), "posed.wrl")
    assert scene.ok
    np.testing.assert_allclose(scene.find("FaceCoord")["point"][0], [0, -0.5, 0])


def test_rig_bytes_and_files(iface, tiny_rig, tmp_path):
    again = iface.Rig.from_bytes(tiny_rig.to_bytes())
    assert again.expression_names == tiny_rig.expression_names
    np.testing.assert_allclose(again.pose({"brow": 1})["points"][0][2], [0, 1.25, 0.1], atol=1e-6)
    path = str(tmp_path / "tiny.rig")
    tiny_rig.save(path)
    loaded = iface.Rig.load(path)
    np.testing.assert_allclose(loaded.pose({"jaw": -1})["points"][0][0], [0, 0.5, 0], atol=1e-7)
    with pytest.raises(iface.Error) as e:
        iface.Rig.from_bytes(b"not a rig at all", "junk.rig")
    assert "junk.rig" in str(e.value)


ACTIONS = """
Action Open 0 10 0
jaw 0 1 8 1 constant 1
Action Raise 0 2 0
brow 0 0 2 0 linear 0 0 2 1
"""
SCRIPT = """
group face alpha 0
at 0 start Open in face
"""


def test_runtime_weights(iface, tiny_rig):
    anim = iface.load_animation(tiny_rig, actions=ACTIONS, script=SCRIPT)
    assert anim.actions == ["Open", "Raise"]
    rt = iface.Runtime(anim)
    rt.load_script()
    # Open's entry envelope (0 1 8 1): level t for t < 1, 1 up to 9, then falling to 0 at 10.
    # One action in an opaque group (alpha 0) gives the scene its value times its level.
    expected = {0.5: 0.5, 5.0: 1.0, 9.5: 0.5, 10.5: 0.0}
    for t, w in expected.items():
        rt.advance_to(t)
        assert rt.time == t
        np.testing.assert_allclose(rt.weights, [w, 0, 0], atol=1e-6)


def test_runtime_live_control(iface, tiny_rig):
    anim = iface.load_animation(tiny_rig.expression_names, actions=[("face.act", ACTIONS)])
    rt = iface.Runtime(anim)
    rt.declare_group("g", 0.0)
    rt.start("Raise", "g")
    rt.advance(0.5)
    # Raise: brow follows the linear curve 0 -> 1 over 2 s, envelope 1 throughout: 0.25 at 0.5 s.
    np.testing.assert_allclose(rt.weights, [0, 0.25, 0], atol=1e-6)
    # Posing with the runtime's weights: points 2 and 3 up by 0.25 * 0.25.
    pts = tiny_rig.pose(rt.weights)["points"][0]
    np.testing.assert_allclose(pts[3], [1, 1.0625, 0], atol=1e-6)
    with pytest.raises(iface.Error):
        rt.start("Rise", "g")


def test_animation_errors_are_located(iface, tiny_rig):
    with pytest.raises(iface.Error) as e:
        iface.load_animation(tiny_rig, actions=[("bad.act", "Action A 0 1 0\nsmile 0 0 1 0 constant 1\n")])
    assert "bad.act:2:1: error:" in str(e.value)


def test_timeline(iface, tiny_rig):
    anim = iface.load_animation(tiny_rig, actions=ACTIONS, script=SCRIPT)
    tl = anim.timeline(fps=2, duration=2)
    assert tl.shape == (5, 3)  # frames at 0, 0.5, 1, 1.5, 2 s
    np.testing.assert_allclose(tl[:, 0], [0, 0.5, 1, 1, 1], atol=1e-6)


def test_bake_wrl(iface, tiny_rig):
    # Three frames at 2 fps: jaw 0, 0.5, 1. The loop lasts (3 - 1) / 2 = 1 s.
    weights = np.array([[0, 0, 0], [0.5, 0, 0], [1, 0, 0]], dtype=np.float32)
    data = iface.bake_wrl(tiny_rig, weights, fps=2, loop=True)
    assert data.startswith(b"#VRML V2.0 utf8")
    scene = iface.parse(data.decode(), "baked.wrl")
    assert scene.ok, [str(d) for d in scene.diagnostics]
    assert scene.nodes("TimeSensor")[0]["cycleInterval"] == 1.0
    ci = scene.nodes("CoordinateInterpolator")[0]
    kv = ci["keyValue"].reshape(len(ci["key"]), 4, 3)
    assert ci["key"][0] == 0 and ci["key"][-1] == 1
    np.testing.assert_allclose(kv[0][0], [0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(kv[-1][0], [0, -0.5, 0], atol=1e-6)
    with pytest.raises(iface.Error):
        iface.bake_wrl(tiny_rig, np.zeros((3, 2)), fps=2)
    # Every way of writing the moving mesh plays the same points; only the split writes normals.
    whole = iface.parse(iface.bake_wrl(tiny_rig, weights, fps=2, parts="whole").decode(), "whole.wrl")
    split = iface.parse(iface.bake_wrl(tiny_rig, weights, fps=2, parts="split").decode(), "split.wrl")
    assert whole.ok and split.ok
    assert not whole.nodes("NormalInterpolator") and not whole.nodes("Normal")
    assert split.nodes("Normal")
    np.testing.assert_allclose(whole.nodes("CoordinateInterpolator")[0]["keyValue"], ci["keyValue"], atol=1e-6)
    with pytest.raises(iface.Error):
        iface.bake_wrl(tiny_rig, weights, fps=2, parts="some")
    # An ease in (jaw 0, 0.04, 0.16, 0.36, 0.64, 1 over six frames) is a straight line at a changing
    # speed: on its pace the mesh keeps its two ends and a ScalarInterpolator gives the places;
    # keyed by the clock it keeps more. Either way the played points at frame 2 (jaw 0.16): the
    # first point at 0.16 x (0, -0.5, 0), by hand from the keys above.
    ease = np.array([[(f / 5) ** 2, 0, 0] for f in range(6)], dtype=np.float32)
    paced = iface.parse(iface.bake_wrl(tiny_rig, ease, fps=5, parts="whole").decode(), "paced.wrl")
    clocked = iface.parse(iface.bake_wrl(tiny_rig, ease, fps=5, parts="whole", pace=False).decode(), "clocked.wrl")
    assert paced.ok and clocked.ok
    pci, cci = paced.nodes("CoordinateInterpolator")[0], clocked.nodes("CoordinateInterpolator")[0]
    assert len(pci["key"]) == 2 and len(cci["key"]) > 2
    assert paced.nodes("ScalarInterpolator") and not clocked.nodes("ScalarInterpolator")
    pace = paced.nodes("ScalarInterpolator")[0]
    place = np.interp(2 / 5, pace["key"], pace["keyValue"])
    pkv = pci["keyValue"].reshape(2, 4, 3)
    played = pkv[0] + (pkv[1] - pkv[0]) * (place - pci["key"][0]) / (pci["key"][1] - pci["key"][0])
    np.testing.assert_allclose(played[0], [0, -0.08, 0], atol=1e-3)


def glb_parts(data):
    # glTF 2.0 GLB container: 12-byte header, then JSON and BIN chunks (length, type, payload).
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert (magic, version, length) == (b"glTF", 2, len(data))
    n, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    doc = json.loads(data[20:20 + n])
    rest = 20 + n
    m, kind = struct.unpack_from("<I4s", data, rest)
    assert kind == b"BIN\0"
    return doc, data[rest + 8:rest + 8 + m]


def read_vec3(doc, binary, index):
    # An accessor of float VEC3, dense or sparse (zeros plus substitutions, glTF 2.0 section 3.6.2.3).
    acc = doc["accessors"][index]
    out = np.zeros((acc["count"], 3), dtype=np.float32)
    if "bufferView" in acc:
        view = doc["bufferViews"][acc["bufferView"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        out[:] = np.frombuffer(binary, np.float32, acc["count"] * 3, start).reshape(-1, 3)
    if "sparse" in acc:
        sp = acc["sparse"]
        iv = doc["bufferViews"][sp["indices"]["bufferView"]]
        dtype = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32}[sp["indices"]["componentType"]]
        idx = np.frombuffer(binary, dtype, sp["count"], iv.get("byteOffset", 0) + sp["indices"].get("byteOffset", 0))
        vv = doc["bufferViews"][sp["values"]["bufferView"]]
        vals = np.frombuffer(binary, np.float32, sp["count"] * 3, vv.get("byteOffset", 0) + sp["values"].get("byteOffset", 0))
        out[idx] = vals.reshape(-1, 3)
    return out


@pytest.mark.skipif("not hasattr(__import__('iface'), 'bake_glb')", reason="built without glTF")
def test_bake_glb(iface, tiny_rig):
    weights = np.array([[0, 0, 0], [1, 0.5, 0]], dtype=np.float32)
    doc, binary = glb_parts(iface.bake_glb(tiny_rig, weights, fps=1))
    mesh = doc["meshes"][0]
    # Only the expressions that move the mesh are its targets: turn is rigid (a node rotation).
    assert mesh["extras"]["targetNames"] == ["jaw", "brow"]
    prim = mesh["primitives"][0]
    pos = read_vec3(doc, binary, prim["attributes"]["POSITION"])
    # Each render vertex's jaw delta is (0, -0.5, 0) where it came from point 0, else 0.
    jaw = read_vec3(doc, binary, prim["targets"][0]["POSITION"])
    for v in range(len(pos)):
        at_point0 = np.allclose(pos[v], [0, 0, 0])
        np.testing.assert_allclose(jaw[v], [0, -0.5, 0] if at_point0 else [0, 0, 0], atol=1e-7)
    assert len(doc["animations"]) == 1


def test_morph_targets(iface, tiny_rig):
    meshes = tiny_rig.morph_targets()
    assert [m["key"] for m in meshes] == ["FaceCoord"]
    m = meshes[0]
    assert m["indices"].shape == (2, 3)  # the quad as two triangles
    src = m["source_point"]
    np.testing.assert_allclose(m["positions"], np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])[src])
    np.testing.assert_allclose(m["normals"], np.tile([0, 0, 1], (len(src), 1)), atol=1e-6)  # flat, facing +z
    # Only the expressions that move the mesh; turn is rigid.
    targets = {t["expression"]: t for t in m["targets"]}
    assert sorted(targets) == ["brow", "jaw"]
    jaw = targets["jaw"]
    assert src[jaw["position_vertices"]].tolist() == [0] * len(jaw["position_vertices"])
    np.testing.assert_allclose(jaw["position_deltas"], np.tile([0, -0.5, 0], (len(jaw["position_vertices"]), 1)))
    # Point 0 moves within the plane z = 0: the normals stay (0, 0, 1).
    assert len(jaw["normal_vertices"]) == 0
    brow = targets["brow"]
    for v, d in zip(brow["position_vertices"], brow["position_deltas"]):
        np.testing.assert_allclose(d, {2: [0, 0.25, 0.1], 3: [0, 0.25, 0]}[int(src[v])], atol=1e-7)
    # Point 2 leaves the plane: some normals change.
    assert len(brow["normal_vertices"]) > 0


def test_pose_colours_in_linear_light(iface):
    # Colour deltas (docs/rig.md): a Color node's colours blend in linear light. 0.5 -> 0.8 (sRGB)
    # at weight 0.5 is, by IEC 61966-2-1 written out here, linear(0.5) + 0.5 (linear(0.8) - linear(0.5)).
    def lin(v):
        return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4

    def quad(c):
        return ("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0 ] }\n"
                "  color DEF C Color { color [ 0.5 0.5 0.5, %s, 0.5 0.5 0.5 ] } coordIndex [ 0 1 2 -1 ] } }\n" % c)
    rig = iface.Rig.extract(iface.parse(quad("0.5 0.5 0.5"), "c.wrl"), [("red", iface.parse(quad("0.8 0.5 0.5"), "r.wrl"))])
    p = rig.pose({"red": 0.5})
    assert len(p["colors"]) == 1
    np.testing.assert_allclose(p["colors"][0][1], [lin(0.5) + 0.5 * (lin(0.8) - lin(0.5)), lin(0.5), lin(0.5)], atol=1e-6)
    np.testing.assert_allclose(p["colors"][0][0], [lin(0.5)] * 3, atol=1e-6)
    # Unclamped in the pose: weight -1 takes the red to linear(0.5) - (linear(0.8) - linear(0.5)) < 0.
    assert rig.pose({"red": -1.0})["colors"][0][1][0] < 0
