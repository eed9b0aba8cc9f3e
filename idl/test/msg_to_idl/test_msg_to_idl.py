#!/usr/bin/env python3
"""Tests of idl/cmake/msg_to_idl.py (run by ctest as test_msg_to_idl, label fast).

- Every idl/ironflight_msgs .msg/.srv converts, with and without --fastddsgen, to an .idl whose
  layout (structs, fields in order, types, array sizes, bounds, constants and values)
  equals ironflight_msgs.layout: the layout of the hand-written .idl files the
  .msg/.srv replaced, so the fastddsgen types and the wire are those of before.
- The rosidl_adapter structure (typedefs, _Constants module, @default, @verbatim,
  @unit, bounds, sequences, empty message) on a fixture, text for text.
- Malformed input: the error names the file and the line.
"""

import glob
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
IDL = os.path.normpath(os.path.join(HERE, '..', '..'))
CONVERTER = os.path.join(IDL, 'cmake', 'msg_to_idl.py')
PACKAGE = os.path.join(IDL, 'ironflight_msgs')
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(CONVERTER))

import idl_layout  # noqa: E402
import msg_to_idl  # noqa: E402


def expected_layouts():
    """{'msg/Name.idl': [layout lines]} from ironflight_msgs.layout."""
    out, current = {}, None
    with open(os.path.join(HERE, 'ironflight_msgs.layout')) as f:
        for line in f.read().splitlines():
            if line.startswith('# ') and line.endswith('.idl'):
                current = out.setdefault(line[2:], [])
            elif line.startswith('#'):
                continue
            elif line:
                current.append(line)
    return out


def sources():
    return sorted(glob.glob(os.path.join(PACKAGE, 'msg', '*.msg')) + glob.glob(os.path.join(PACKAGE, 'srv', '*.srv')))


class IronflightMsgs(unittest.TestCase):
    def test_every_file_has_the_layout_of_the_former_idl(self):
        expected = expected_layouts()
        seen = set()
        for path in sources():
            rel = os.path.relpath(os.path.splitext(path)[0] + '.idl', PACKAGE)
            seen.add(rel)
            for for_fastddsgen in (False, True):
                with self.subTest(file=rel, for_fastddsgen=for_fastddsgen):
                    text = msg_to_idl.convert('ironflight_msgs', path, for_fastddsgen)
                    self.assertEqual(idl_layout.layout(text, rel), expected.get(rel))
        self.assertEqual(seen, set(expected), 'a .msg/.srv is missing or a former .idl has no source')

    def test_fastddsgen_variant_is_rosidl_output_without_comment_annotations(self):
        for path in sources():
            kept, in_verbatim = [], False
            for line in msg_to_idl.convert('ironflight_msgs', path, False).splitlines():
                in_verbatim = in_verbatim or line.lstrip().startswith('@verbatim (')
                if not in_verbatim and not line.lstrip().startswith('@unit ('):
                    kept.append(line)
                in_verbatim = in_verbatim and not line.endswith(')')
            self.assertEqual(msg_to_idl.convert('ironflight_msgs', path, True).splitlines(), kept, path)

    def test_no_hand_written_idl_left_in_the_package(self):
        self.assertEqual(glob.glob(os.path.join(PACKAGE, '*', '*.idl')), [])

    def test_colcon_package_lists_every_source(self):
        with open(os.path.join(PACKAGE, 'CMakeLists.txt')) as f:
            cmake = f.read()
        for path in sources():
            self.assertIn('"%s"' % os.path.relpath(path, PACKAGE), cmake)


FIXTURE_MSG = '''\
# Message comment,
#   second line.

# A constant comment.
int32 MINUS_ONE=-1
uint16 HEX=0x10
float64 HALF=0.5
bool YES=true
string NAME="jet \\"one\\""
# Heading of the vehicle [rad].
float64 heading 0.25
  # continued on an indented line
float32[3] gains [1.0, 2.0, 3.0]
geometry_msgs/Vector3[2] pair
string<=8 tag "abc"
int16[] samples
uint8[<=5] small
string<=4[<=2] names
bool flag True
Other local
'''

FIXTURE_IDL = '''\
// generated from rosidl_adapter/resource/msg.idl.em
// with input from demo_msgs/msg/Fixture.msg
// generated code does not contain a copyright notice

#include "demo_msgs/msg/Other.idl"
#include "geometry_msgs/msg/Vector3.idl"

module demo_msgs {
  module msg {
    typedef float float__3[3];
    typedef geometry_msgs::msg::Vector3 geometry_msgs__msg__Vector3;
    typedef geometry_msgs__msg__Vector3 geometry_msgs__msg__Vector3__2[2];
    module Fixture_Constants {
      @verbatim (language="comment", text=
        "A constant comment.")
      const int32 MINUS_ONE = -1;
      const uint16 HEX = 16;
      const double HALF = 0.5;
      const boolean YES = TRUE;
      const string NAME = "jet \\"one\\"";
    };
    @verbatim (language="comment", text=
      "Message comment," "\\n"
      "  second line.")
    struct Fixture {
      @verbatim (language="comment", text=
        "Heading of the vehicle." "\\n"
        "continued on an indented line")
      @default (value=0.25)
      @unit (value="rad")
      double heading;

      @default (value="(1.0, 2.0, 3.0)")
      float__3 gains;

      geometry_msgs__msg__Vector3__2 pair;

      @default (value="abc")
      string<8> tag;

      sequence<int16> samples;

      sequence<uint8, 5> small;

      sequence<string<4>, 2> names;

      @default (value=TRUE)
      boolean flag;

      demo_msgs::msg::Other local;
    };
  };
};
'''


class RosidlStructure(unittest.TestCase):
    def convert_text(self, name, text, for_fastddsgen=False):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, name)
            with open(path, 'w') as f:
                f.write(text)
            return msg_to_idl.convert('demo_msgs', path, for_fastddsgen)

    def test_fixture_text(self):
        self.assertEqual(self.convert_text('Fixture.msg', FIXTURE_MSG), FIXTURE_IDL)

    def test_fastddsgen_variant_refuses_array_defaults(self):
        # fastddsgen 2.3.0 turns an array @default into memset(&m, "(1.0, ...)", ...).
        with self.assertRaisesRegex(msg_to_idl.SpecError, r'X\.msg:2: default value of array field'):
            self.convert_text('X.msg', 'float64 a 1.5\nfloat32[3] gains [1.0, 2.0, 3.0]\n', True)
        text = self.convert_text('X.msg', 'float64 a 1.5\nbool b true\nstring c "x"\n', True)
        self.assertIn('      @default (value=1.5)\n      double a;', text)
        self.assertIn('      @default (value=TRUE)\n      boolean b;', text)

    def test_empty_message_and_service(self):
        text = self.convert_text('Trigger.srv', '---\nbool success\nstring message\n')
        self.assertIn('    struct Trigger_Request {\n      uint8 structure_needs_at_least_one_member;\n    };', text)
        self.assertIn('module demo_msgs {\n  module srv {', text)
        self.assertEqual(idl_layout.layout(text)[-2:], ['field demo_msgs::srv::Trigger_Response.success boolean',
                                                        'field demo_msgs::srv::Trigger_Response.message string'])

    def test_multi_line_constant_comment_on_one_line(self):
        # struct.idl.em's line continuations put a constant's literals on one line.
        text = self.convert_text('C.msg', 'int8 A=1  # one\n  # two\n')
        self.assertIn('      @verbatim (language="comment", text=\n        "one" "\\n"        "two")\n', text)


class Errors(unittest.TestCase):
    def run_converter(self, name, text):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, name)
            with open(path, 'w') as f:
                f.write(text)
            r = subprocess.run([sys.executable, CONVERTER, 'demo_msgs', path, os.path.join(d, 'out.idl')],
                               capture_output=True, text=True)
            return r.returncode, r.stderr.replace(path, 'FILE'), os.path.exists(os.path.join(d, 'out.idl'))

    def test_output_rewritten_only_when_its_text_changes(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, 'A.msg')
            out = os.path.join(d, 'A.idl')
            with open(path, 'w') as f:
                f.write('# one\nuint8 a\n')
            cmd = [sys.executable, CONVERTER, '--fastddsgen', 'demo_msgs', path, out]
            subprocess.run(cmd, check=True)
            os.utime(out, (1, 1))
            with open(path, 'w') as f:
                f.write('# another comment\nuint8 a\n')
            subprocess.run(cmd, check=True)
            self.assertEqual(os.stat(out).st_mtime, 1)  # comment-only edit: same text
            with open(path, 'w') as f:
                f.write('uint16 a\n')
            subprocess.run(cmd, check=True)
            self.assertNotEqual(os.stat(out).st_mtime, 1)

    def test_fastddsgen_flag(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, 'A.msg')
            with open(path, 'w') as f:
                f.write('# doc\nuint8[2] pair [1, 2]\n')
            out = os.path.join(d, 'sub', 'A.idl')
            r = subprocess.run([sys.executable, CONVERTER, 'demo_msgs', path, out], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(out) as f:
                self.assertIn('@default (value="(1, 2)")', f.read())
            r = subprocess.run([sys.executable, CONVERTER, '--fastddsgen', 'demo_msgs', path, out],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 1)
            self.assertIn(f'error: {path}:2: default value of array field', r.stderr)

    def assertFails(self, name, text, expected):
        rc, err, wrote = self.run_converter(name, text)
        self.assertEqual(rc, 1, err)
        self.assertFalse(wrote)
        self.assertIn(expected, err)

    def test_malformed_lines_name_file_and_line(self):
        self.assertFails('Bad.msg', '# doc\nuint8 ok\nfloat64\n', "error: FILE:3: 'float64' is not a field or constant")
        self.assertFails('Bad.msg', 'uint8 a\n\nuint9 b\n', "error: FILE:3: 'uint9' is not a valid message name")
        self.assertFails('Bad.msg', 'uint8 X=300\n', 'error: FILE:1: value 300 is out of range [0, 255] for uint8')
        self.assertFails('Bad.msg', 'uint8 BadName=1\n', "error: FILE:1: 'BadName' is not a valid constant name")
        self.assertFails('Bad.msg', 'uint8 Field\n', "error: FILE:1: 'Field' is not a valid field name")
        self.assertFails('Bad.msg', 'uint8 a\nuint8 a\n', "error: FILE:2: field 'a' is defined twice")
        self.assertFails('Bad.msg', 'float64[0] a\n', 'error: FILE:1: array size in')
        self.assertFails('Bad.msg', 'float64[2] a [1.0]\n', 'error: FILE:1: array default must have exactly 2')
        self.assertFails('Bad.msg', 'time stamp\n', "error: FILE:1: 'time' is a ROS 1 type")

    def test_service_separator(self):
        self.assertFails('Bad.srv', 'uint8 a\n', "needs exactly one '---' line")
        self.assertFails('Bad.srv', 'uint8 a\n---\n---\n', "error: FILE:3: a .srv needs exactly one '---'")
        self.assertFails('Bad.srv', 'uint8 a\n---\nbool\n', "error: FILE:3: 'bool' is not a field")

    def test_missing_file(self):
        r = subprocess.run([sys.executable, CONVERTER, 'demo_msgs', '/nonexistent/X.msg', '/tmp/x.idl'],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertIn('/nonexistent/X.msg', r.stderr)


if __name__ == '__main__':
    unittest.main()
