"""``ros2msg`` schema text of a message type, as rosbag2 writes it into MCAP: the type's ``.msg``
text, then for every nested type (depth first, each once) a separator line of 80 ``=``, a line
``MSG: pkg/Type`` and that type's ``.msg`` text. Readers need nothing else to decode the bag."""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
}  # fmt: skip
SEPARATOR = "=" * 80


def _msg_file(pkg: str, name: str) -> Path:
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory(pkg)) / "msg" / f"{name}.msg"


def split_type(type_name: str) -> tuple[str, str]:
    """'std_msgs/msg/Header' or 'std_msgs/Header' -> ('std_msgs', 'Header')."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise ValueError(f"not a message type name: {type_name!r}")


def field_types(text: str, pkg: str) -> list[str]:
    """The non-primitive field types of a ``.msg`` text, as 'pkg/Type'."""
    out = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        tokens = line.split()
        if len(tokens) < 2 or "=" in tokens[1] or "=" in tokens[0]:
            continue  # a constant ("uint8 ARROW=0") or not a field
        base = re.sub(r"\[.*\]$", "", tokens[0])
        base = re.sub(r"<=\d+$", "", base)
        if base in PRIMITIVES:
            continue
        if base == "Header":
            out.append("std_msgs/Header")
        elif "/" in base:
            p, n = split_type(base)
            out.append(f"{p}/{n}")
        else:
            out.append(f"{pkg}/{base}")
    return out


@cache
def message_definition(type_name: str) -> str:
    """Full ``ros2msg`` text for ``type_name`` with every nested definition appended."""
    pkg, name = split_type(type_name)
    main = _msg_file(pkg, name).read_text()
    parts = [main.rstrip("\n")]
    seen: set[str] = set()

    def visit(text: str, owner_pkg: str) -> None:
        for t in field_types(text, owner_pkg):
            if t in seen:
                continue
            seen.add(t)
            p, n = split_type(t)
            body = _msg_file(p, n).read_text()
            parts.append(f"{SEPARATOR}\nMSG: {t}\n{body.rstrip(chr(10))}")
            visit(body, p)

    visit(main, pkg)
    return "\n".join(parts) + "\n"
