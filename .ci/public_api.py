"""Each crate's public surface, as one sorted line per item, from rustdoc's JSON output.

Usage: python3 .ci/public_api.py target/doc/CRATE.json > CRATE/public-api.txt

Walks the crate from its root the way a user's `use` does: public modules, the items
they hold and the names they re-export (a glob re-export lists what it brings in), plus
the public fields, variants, methods and associated items of each type and trait. A
line is `path kind`; a re-export of an item listed where it is defined is `path kind = PATH`;
a name re-exported from another crate is `path re-export SOURCE`.
Only names are listed, not signatures: the list changes when an item appears, goes or
moves, which is what a reviewer must see.
"""

import json
import sys

KINDS = {
    "module", "struct", "enum", "trait", "function", "constant", "static",
    "type_alias", "macro", "union", "trait_alias", "proc_macro",
}


def main(path):
    doc = json.load(open(path))
    index = doc["index"]
    lines = set()
    seen = set()

    def item(i):
        return index.get(str(i))

    def kind(it):
        return next(iter(it["inner"]))

    def members(it, path):
        inner = it["inner"]
        k = kind(it)
        if k == "struct":
            fields = inner["struct"]["kind"]
            if isinstance(fields, dict) and "plain" in fields:
                for f in fields["plain"]["fields"]:
                    fi = item(f)
                    if fi and fi["visibility"] == "public":
                        lines.add(f"{path}.{fi['name']} field")
            impls = inner["struct"]["impls"]
        elif k == "enum":
            for v in inner["enum"]["variants"]:
                vi = item(v)
                if vi:
                    lines.add(f"{path}::{vi['name']} variant")
            impls = inner["enum"]["impls"]
        elif k == "trait":
            for t in inner["trait"]["items"]:
                ti = item(t)
                if ti:
                    lines.add(f"{path}::{ti['name']} {kind(ti)}")
            return
        else:
            return
        for i in impls:
            im = item(i)
            if not im or im["inner"]["impl"]["trait"] is not None:
                continue
            if im["inner"]["impl"].get("is_synthetic") or im["inner"]["impl"].get("blanket_impl"):
                continue
            for m in im["inner"]["impl"]["items"]:
                mi = item(m)
                if mi and mi["visibility"] == "public":
                    lines.add(f"{path}::{mi['name']} {kind(mi)}")

    def visit(module, path):
        if (module["id"], path) in seen:
            return
        seen.add((module["id"], path))
        for i in module["inner"]["module"]["items"]:
            it = item(i)
            if it is None or it["visibility"] != "public":
                continue
            k = kind(it)
            if k == "use":
                use = it["inner"]["use"]
                target = item(use["id"]) if use["id"] is not None else None
                if use["is_glob"]:
                    if target and kind(target) == "module":
                        visit(target, path)
                    else:
                        lines.add(f"{path}::* re-export {use['source']}::*")
                    continue
                name = f"{path}::{use['name']}"
                if target is None:
                    lines.add(f"{name} re-export {use['source']}")
                    continue
                if target["id"] in reachable and name != reachable[target["id"]]:
                    lines.add(f"{name} {kind(target)} = {reachable[target['id']]}")
                else:
                    add(target, name)
            elif k in KINDS:
                add(it, f"{path}::{it['name']}")

    def add(it, name):
        k = kind(it)
        lines.add(f"{name} {k}")
        if k == "module":
            visit(it, name)
        else:
            members(it, name)

    # Items reachable where they are defined (through public modules): a re-export of one
    # is listed as `name kind = path`, its members once, at the definition.
    reachable = {}

    def defined(module, path):
        for i in module["inner"]["module"]["items"]:
            it = item(i)
            if it is None or it["visibility"] != "public" or kind(it) == "use":
                continue
            reachable[it["id"]] = f"{path}::{it['name']}"
            if kind(it) == "module":
                defined(it, reachable[it["id"]])

    root = item(doc["root"])
    defined(root, root["name"])
    visit(root, root["name"])
    print("\n".join(sorted(lines)))


if __name__ == "__main__":
    main(sys.argv[1])
