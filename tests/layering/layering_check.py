#!/usr/bin/env python3
"""The layering rule of ARCHITECTURE.md, checked on the tree.

A folder is a library; each may use only the folders and outside libraries its row of the
table allows. This reads two things and fails on either:
  * every `#include` of every .h/.cc file, mapped to the folder or outside library it names;
  * every `target_link_libraries` of every CMakeLists.txt, mapped the same way.

  layering_check.py ROOT          check the tree at ROOT (exit 1 and one line per breach)
  layering_check.py --self-test   plant breaches in a scratch tree and check they are found
"""
import os
import re
import sys
import tempfile

# Folder -> what it may use. Folder names are repo paths; other names are outside libraries.
# The standard library is always allowed.
ALLOWED = {
    "core": {"eigen"},
    "proto": {"protobuf", "grpc", "proto_messages"},
    "io": {"core", "proto_messages", "protobuf", "absl", "eigen"},
    "cli": {"absl"},
    "report": {"core", "eigen"},
    "model": {"core", "io", "proto_messages", "protobuf", "absl", "openssl", "eigen"},
    "model/torch": {"model", "core", "io", "proto_messages", "protobuf", "absl", "torch", "eigen"},
    "tools": {"model", "cli", "core", "io", "proto_messages", "protobuf", "absl", "eigen"},
    "server": {"core", "io", "model", "cli", "proto_messages", "proto_grpc", "protobuf", "grpc",
               "prometheus", "absl", "openssl", "eigen"},
    "trainer": {"core", "io", "model", "model/torch", "report", "cli", "proto_messages",
                "protobuf", "torch", "absl", "eigen"},
    "simclient": {"core", "io", "report", "cli", "proto_messages", "proto_grpc", "protobuf",
                  "grpc", "absl", "eigen"},
}
FOLDERS = sorted(ALLOWED, key=len, reverse=True)  # model/torch before model

# Include prefix -> what it names (checked in order).
INCLUDE_RULES = [
    (re.compile(r"^uavcr/v1/.*\.grpc\.pb\.h$|^grpc/health/v1/.*\.grpc\.pb\.h$"), "proto_grpc"),
    (re.compile(r"^(uavcr|grpc/health)/v1/.*\.pb\.h$"), "proto_messages"),
    (re.compile(r"^(torch|ATen|c10|caffe2)/"), "torch"),
    (re.compile(r"^(grpcpp|grpc\+\+|grpc)/"), "grpc"),
    (re.compile(r"^google/protobuf/"), "protobuf"),
    (re.compile(r"^prometheus/"), "prometheus"),
    (re.compile(r"^absl/"), "absl"),
    (re.compile(r"^openssl/"), "openssl"),
    (re.compile(r"^(Eigen|unsupported/Eigen)/"), "eigen"),
]

# CMake link item -> what it names.
LINK_RULES = [
    (re.compile(r"^uavcr::proto_messages$"), "proto_messages"),
    (re.compile(r"^uavcr::proto_grpc$"), "proto_grpc"),
    (re.compile(r"^uavcr::model_torch$"), "model/torch"),
    (re.compile(r"^uavcr::(core|io|cli|report|model|server|simclient)$"), None),  # folder name
    (re.compile(r"^\$\{TORCH_LIBRARIES\}$|^torch"), "torch"),
    (re.compile(r"^gRPC::"), "grpc"),
    (re.compile(r"^protobuf::"), "protobuf"),
    (re.compile(r"^prometheus-cpp::"), "prometheus"),
    (re.compile(r"^absl::"), "absl"),
    (re.compile(r"^OpenSSL::"), "openssl"),
    (re.compile(r"^Eigen3::"), "eigen"),
]
# Words of target_link_libraries that name no library.
LINK_KEYWORDS = {"PUBLIC", "PRIVATE", "INTERFACE", "uavcr_warnings"}

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')


def folder_of(path):
    """The library folder a repo-relative path lies in, or None (tests, deploy, ...)."""
    for f in FOLDERS:
        if path == f or path.startswith(f + "/"):
            return f
    return None


def named_by_include(inc):
    """What an include names: a folder, an outside library, or None (standard library)."""
    for rx, name in INCLUDE_RULES:
        if rx.search(inc):
            return name
    if "/" in inc:
        return folder_of(inc) or folder_of(os.path.dirname(inc))
    return None


def named_by_link(item):
    for rx, name in LINK_RULES:
        m = rx.search(item)
        if m:
            return name if name else item.split("::", 1)[1]
    return None


def source_files(root):
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        dirnames[:] = [d for d in dirnames if not d.startswith(".") and not d.startswith("build")]
        if rel_dir.startswith("build"):
            continue
        for name in filenames:
            yield os.path.normpath(os.path.join(rel_dir, name))


def link_items(cmake_text):
    """(target, item) for every item of every target_link_libraries call."""
    text = re.sub(r"#[^\n]*", "", cmake_text)
    for m in re.finditer(r"target_link_libraries\s*\(([^)]*)\)", text):
        words = m.group(1).split()
        if not words:
            continue
        for w in words[1:]:
            if w not in LINK_KEYWORDS:
                yield words[0], w


def check(root):
    breaches = []
    for rel in source_files(root):
        folder = folder_of(rel)
        if folder is None:
            continue
        path = os.path.join(root, rel)
        if rel.endswith((".h", ".cc")):
            with open(path, encoding="utf-8", errors="replace") as f:
                for lineno, line in enumerate(f, 1):
                    m = INCLUDE_RE.match(line)
                    if not m:
                        continue
                    named = named_by_include(m.group(1))
                    if named and named != folder and named not in ALLOWED[folder]:
                        breaches.append(f"{rel}:{lineno}: {folder}/ may not include "
                                        f"{m.group(1)} ({named})")
        elif os.path.basename(rel) == "CMakeLists.txt":
            with open(path, encoding="utf-8") as f:
                text = f.read()
            for target, item in link_items(text):
                named = named_by_link(item)
                if named and named != folder and named not in ALLOWED[folder]:
                    breaches.append(f"{rel}: target {target} of {folder}/ may not link "
                                    f"{item} ({named})")
    return breaches


def self_test():
    """Each planted breach must be reported, and a clean tree must pass."""
    planted = {
        "core/a.cc": '#include "io/scenario_file.h"\n',
        "core/b.h": "#include <grpcpp/grpcpp.h>\n",
        "report/c.cc": '#include "model/model_store.h"\n',
        "trainer/d.cc": '#include "uavcr/v1/advisory_service.grpc.pb.h"\n',
        "simclient/e.cc": '#include "server/pipeline.h"\n',
        "server/f.cc": "#include <torch/torch.h>\n",
        "io/CMakeLists.txt": "add_library(uavcr_io x.cc)\n"
                             "target_link_libraries(uavcr_io\n  PUBLIC uavcr::core uavcr::cli)\n",
        "trainer/CMakeLists.txt": "target_link_libraries(t PRIVATE gRPC::grpc++)\n",
    }
    clean = {
        "core/ok.cc": '#include "core/cpa.h"\n#include <Eigen/Core>\n#include <vector>\n',
        "io/ok.cc": '#include "core/traffic.h"\n#include "uavcr/v1/traffic.pb.h"\n',
        "model/torch/ok.cc": '#include "model/weights_file.h"\n#include <torch/torch.h>\n',
        "trainer/CMakeLists.txt": "target_link_libraries(t PUBLIC uavcr::model_torch # gRPC::x\n"
                                  "  PRIVATE uavcr_warnings)\n",
        "tests/anything.cc": '#include "server/pipeline.h"\n#include <torch/torch.h>\n',
    }
    for files, want in ((planted, len(planted)), (clean, 0)):
        with tempfile.TemporaryDirectory() as root:
            for rel, text in files.items():
                os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
                with open(os.path.join(root, rel), "w") as f:
                    f.write(text)
            found = check(root)
            if len(found) != want:
                print(f"self-test: expected {want} breach(es), found {len(found)}:")
                print("\n".join(found))
                return 1
    print(f"self-test: {len(planted)} planted breaches found, clean tree passes")
    return 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) == 2 else 2
    breaches = check(argv[1])
    for b in breaches:
        print(b)
    if breaches:
        print(f"layering: {len(breaches)} breach(es) of ARCHITECTURE.md's table")
        return 1
    print("layering: every include and link follows ARCHITECTURE.md's table")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
