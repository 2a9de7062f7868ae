"""The registry's build memo (``reusing_builds``) is per thread and ends with its block."""

from __future__ import annotations

import threading
from types import SimpleNamespace

from fourdof.registry import Registry


def _section(data):
    return SimpleNamespace(file="car.toml", path="front.kinematics", data=data)


def test_reusing_builds_is_per_thread_and_scoped():
    reg = Registry("test")
    built = []

    @reg.register("thing")
    def _build(section, **kw):
        built.append(section.data["k"])
        return object()

    sec = _section({"k": 1})
    with reg.reusing_builds():
        a, b = reg.get("thing")(sec), reg.get("thing")(sec)
        assert a is b and built == [1]  # reused inside the block
        seen = {}

        def other():  # another thread inside the same block has no memo of its own
            seen["same"] = reg.get("thing")(sec) is a

        t = threading.Thread(target=other)
        t.start()
        t.join()
        assert seen["same"] is False and built == [1, 1]
    c = reg.get("thing")(sec)  # after the block: built afresh
    assert c is not a and built == [1, 1, 1]
