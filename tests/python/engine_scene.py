"""engine_scene: the small shear scene the engine's script tests run (N = 100, one thread, a
strain of 0.06 in six outputs), and byte comparison of files."""

SCENE = """[run]
flow = "shear"
rate = 0.05
strain = 0.06

[particles.generator]
n = 100
phi = 0.54
aspect = [1, 1, 1]
seed = 5

[numerics]
threads = 1
"""


def same_bytes(a, b):
    with open(a, "rb") as f, open(b, "rb") as g:
        return f.read() == g.read()
