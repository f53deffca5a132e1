# pytest setup for the Python bindings: the module is imported from the build tree
# (IFACE_PYTHON_DIR, set by the ctest test), and a tiny hand-written face is shared by the tests.
import os
import sys

import pytest

sys.path.insert(0, os.environ.get("IFACE_PYTHON_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "python")))

# Four points in the z = 0 plane, one quad; the head Transform carries the rigid expression.
CANONICAL = """#VRML V2.0 utf8
DEF Head Transform {
  children Shape {
    geometry IndexedFaceSet {
      coord DEF FaceCoord Coordinate { point [0 0 0, 1 0 0, 0 1 0, 1 1 0] }
      coordIndex [0 1 3 2 -1]
    }
  }
}
"""


def face(points="0 0 0, 1 0 0, 0 1 0, 1 1 0", rotation="0 0 1 0"):
    return CANONICAL.replace("0 0 0, 1 0 0, 0 1 0, 1 1 0", points).replace(
        "DEF Head Transform {", "DEF Head Transform {\n  rotation %s" % rotation)


# jaw: point 0 down by 0.5; brow: points 2 and 3 up by 0.25 (point 2 also forward by 0.1);
# turn: the head turned 0.5 rad about +y.
EXPRESSIONS = [
    ("jaw", face(points="0 -0.5 0, 1 0 0, 0 1 0, 1 1 0")),
    ("brow", face(points="0 0 0, 1 0 0, 0 1.25 0.1, 1 1.25 0")),
    ("turn", face(rotation="0 1 0 0.5")),
]


@pytest.fixture(scope="session")
def iface():
    import iface as module
    return module


@pytest.fixture(scope="session")
def tiny_rig(iface):
    canonical = iface.parse(face(), "canonical.wrl")
    assert canonical.ok, [str(d) for d in canonical.diagnostics]
    exprs = [(name, iface.parse(text, name + ".wrl")) for name, text in EXPRESSIONS]
    return iface.Rig.extract(canonical, exprs)
