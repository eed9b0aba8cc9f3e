#!/usr/bin/env python3
"""Converts ROS 2 .msg / .srv files to .idl the way Humble's rosidl_adapter does.

The output has rosidl_adapter's structure (msg.idl.em, srv.idl.em, struct.idl.em):
sorted #includes of the field types, module <pkg> { module msg|srv { ... } }, one
typedef per fixed-size array type (typedef double double__4[4];), constants in a
module <Name>_Constants, @default annotations for default values, string<N> and
sequence<T, N> for bounds, comments as @verbatim annotations and [unit] in a comment
as @unit. Parsing follows rosidl_adapter/parser.py (parse_message_string,
process_comments), with errors that name the file and line.

--fastddsgen writes what fastddsgen 2.3.0 (the project build) can compile: no @verbatim
or @unit annotations (its lexer rejects the escape sequences of rosidl's multi-line
comments, "\\n", it does not know @unit, and it copies no comments into C++), and a
default value for an array or sequence is an error (fastddsgen would initialise the
member with memset from the string literal). Types, names, order and scalar @default
values are the same. The output file is rewritten only when its text changes, so a
comment-only edit of a .msg reruns neither fastddsgen nor the compiler.

Only the Python standard library is used (the build runs this before fastddsgen).

  msg_to_idl.py [--fastddsgen] PACKAGE INPUT.msg|INPUT.srv OUTPUT.idl
"""

import argparse
import os
import re
import sys
import textwrap

PRIMITIVE_TO_IDL = {
    'bool': 'boolean',
    'byte': 'octet',
    'char': 'uint8',
    'int8': 'int8',
    'uint8': 'uint8',
    'int16': 'int16',
    'uint16': 'uint16',
    'int32': 'int32',
    'uint32': 'uint32',
    'int64': 'int64',
    'uint64': 'uint64',
    'float32': 'float',
    'float64': 'double',
    'string': 'string',
    'wstring': 'wstring',
}

PACKAGE_NAME = re.compile(r'^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$')
FIELD_NAME = PACKAGE_NAME
MESSAGE_NAME = re.compile(r'^[A-Z][A-Za-z0-9]*$')
CONSTANT_NAME = re.compile(r'^[A-Z]([A-Z0-9_]?[A-Z0-9]+)*$')
UNIT = re.compile(r'(\s*\[([^,\]]+)\])')


class SpecError(Exception):
    """A malformed .msg/.srv: the message names the file and the line."""


class Type:
    """A field type: primitive or pkg/Name, with optional string bound and array part."""

    def __init__(self, text, context_pkg, where):
        self.text = text
        self.is_array = text.endswith(']')
        self.array_size = None
        self.is_upper_bound = False
        base = text
        if self.is_array:
            index = text.rfind('[')
            if index < 0:
                raise SpecError(f"{where}: type '{text}' ends with ']' but has no '['")
            size = text[index + 1:-1]
            base = text[:index]
            if size:
                self.is_upper_bound = size.startswith('<=')
                if self.is_upper_bound:
                    size = size[2:]
                if not size.isdigit() or int(size) <= 0:
                    raise SpecError(f"{where}: array size in '{text}' must be an integer > 0, "
                                    "optionally prefixed with '<='")
                self.array_size = int(size)
        self.string_bound = None
        self.pkg = None
        if base in PRIMITIVE_TO_IDL:
            self.name = base
        elif base.startswith(('string<=', 'wstring<=')):
            self.name, _, bound = base.partition('<=')
            if not bound.isdigit() or int(bound) <= 0:
                raise SpecError(f"{where}: string bound in '{text}' must be an integer > 0")
            self.string_bound = int(bound)
        elif base in ('time', 'duration'):
            raise SpecError(f"{where}: '{base}' is a ROS 1 type; use builtin_interfaces/Time or /Duration")
        else:
            parts = base.split('/')
            if len(parts) == 2:
                self.pkg, self.name = parts
            elif len(parts) == 1:
                self.pkg, self.name = context_pkg, base
            else:
                raise SpecError(f"{where}: '{base}' is not a valid type name")
            if not PACKAGE_NAME.match(self.pkg):
                raise SpecError(f"{where}: '{self.pkg}' is not a valid package name "
                                f"(pattern {PACKAGE_NAME.pattern})")
            if not MESSAGE_NAME.match(self.name):
                raise SpecError(f"{where}: '{self.name}' is not a valid message name, or an unknown "
                                f"primitive type (pattern {MESSAGE_NAME.pattern})")

    def is_primitive(self):
        return self.pkg is None

    def is_fixed_size_array(self):
        return self.is_array and self.array_size is not None and not self.is_upper_bound

    def base_idl(self):
        if self.is_primitive():
            idl = PRIMITIVE_TO_IDL[self.name]
            if self.string_bound is not None:
                idl += f'<{self.string_bound}>'
            return idl
        return f'{self.pkg}::msg::{self.name}'

    def idl(self):
        """rosidl_adapter's get_idl_type()."""
        base = self.base_idl()
        if not self.is_array:
            return base
        if self.is_fixed_size_array():
            return f'{base}[{self.array_size}]'
        if not self.is_upper_bound:
            return f'sequence<{base}>'
        return f'sequence<{base}, {self.array_size}>'

    def include(self):
        return None if self.is_primitive() else f'{self.pkg}/msg/{self.name}.idl'


def parse_primitive_value(type_name, string_bound, text, where):
    """rosidl_adapter's parse_primitive_value_string(): a Python bool, int, float or str."""
    if type_name == 'bool':
        if text.lower() not in ('true', '1', 'false', '0'):
            raise SpecError(f"{where}: value '{text}' must be true/1 or false/0 for bool")
        return text.lower() in ('true', '1')
    if type_name in ('float32', 'float64'):
        try:
            return float(text)
        except ValueError:
            raise SpecError(f"{where}: value '{text}' is not a floating point number ('.' separator)")
    if type_name in ('byte', 'char') or type_name.startswith(('int', 'uint')):
        if type_name in ('byte', 'char'):
            low, high = 0, 255
        else:
            unsigned = type_name.startswith('u')
            bits = int(type_name[4 if unsigned else 3:])
            low = 0 if unsigned else -(2 ** (bits - 1))
            high = 2 ** (bits if unsigned else bits - 1) - 1
        try:
            value = int(text, 0) if not re.match(r'^[-+]?[0-9]+$', text) else int(text)
        except ValueError:
            raise SpecError(f"{where}: value '{text}' is not an integer")
        if not low <= value <= high:
            raise SpecError(f"{where}: value {value} is out of range [{low}, {high}] for {type_name}")
        return value
    # string / wstring
    for quote in ('"', "'"):
        if len(text) >= 2 and text.startswith(quote) and text.endswith(quote):
            text = text[1:-1]
            if re.search(r'(?<!\\)%s' % quote, text):
                raise SpecError(f"{where}: string inner quotes not properly escaped")
            text = text.replace('\\' + quote, quote)
            break
    if string_bound is not None and len(text) > string_bound:
        raise SpecError(f"{where}: string '{text}' exceeds its bound of {string_bound} characters")
    return text


def parse_default(type_, text, where):
    if not type_.is_primitive():
        raise SpecError(f"{where}: a field of type '{type_.text}' cannot have a default value")
    if not type_.is_array:
        return parse_primitive_value(type_.name, type_.string_bound, text, where)
    if not (text.startswith('[') and text.endswith(']')):
        raise SpecError(f"{where}: array default '{text}' must start with '[' and end with ']'")
    inner = text[1:-1]
    if type_.name in ('string', 'wstring'):
        items = [s.strip() for s in re.findall(r'''\s*("(?:[^"\\]|\\.)*"|'(?:[^'\\]|\\.)*'|[^,]+)\s*,?''', inner)]
    else:
        items = [s.strip() for s in inner.split(',')] if inner.strip() else []
    if type_.is_fixed_size_array() and len(items) != type_.array_size:
        raise SpecError(f"{where}: array default must have exactly {type_.array_size} elements, not {len(items)}")
    if type_.is_upper_bound and len(items) > type_.array_size:
        raise SpecError(f"{where}: array default must have at most {type_.array_size} elements, not {len(items)}")
    return [parse_primitive_value(type_.name, type_.string_bound, s, where) for s in items]


class Member:
    """A field (default may be None) or a constant (is_constant)."""

    def __init__(self, type_, name, value, is_constant, where):
        self.where = where
        self.type = type_
        self.name = name
        self.value = value
        self.is_constant = is_constant
        self.comment = []
        self.unit = None


class Message:
    def __init__(self, name):
        self.name = name
        self.comment = []
        self.unit = None
        self.fields = []
        self.constants = []


def process_comments(item):
    """rosidl_adapter's process_comments(): [unit] extraction, blank-line trimming, dedent."""
    lines = item.comment
    if not lines:
        return
    matches = UNIT.findall('\n'.join(lines))
    if len(matches) == 1:
        item.unit = matches[0][1]
        lines = [line.replace(matches[0][0], '') for line in lines]
    while lines and lines[0] == '':
        del lines[0]
    while lines and lines[-1] == '':
        del lines[-1]
    i = 1
    while i < len(lines):
        if lines[i] == '' and lines[i - 1] == '':
            del lines[i]
            continue
        i += 1
    item.comment = textwrap.dedent('\n'.join(lines)).split('\n') if lines else []


def parse_message(pkg, name, lines, path, first_line):
    """rosidl_adapter's parse_message_string(); lines[i] is line first_line + i of path."""
    msg = Message(name)
    lines = [line.replace('\t', ' ') for line in lines]
    # File-level comments: the leading lines that start with '#'.
    n = 0
    while n < len(lines) and lines[n].startswith('#'):
        n += 1
    msg.comment = [line.lstrip('#') for line in lines[:n]]
    current_comments = []
    last = None
    for offset in range(n, len(lines)):
        where = f'{path}:{first_line + offset}'
        line = lines[offset].rstrip()
        if not line:
            continue
        index = line.find('#')
        if index >= 0:
            comment = line[index:].lstrip('#')
            line = line[:index]
            if line and not line.strip():
                # An indented comment line continues the previous field's / constant's comment.
                if last is not None:
                    last.comment.append(comment)
                continue
            current_comments.append(comment)
            line = line.rstrip()
            if not line:
                continue
        type_text, _, rest = line.partition(' ')
        rest = rest.lstrip()
        if not rest:
            raise SpecError(f"{where}: '{line.strip()}' is not a field or constant definition "
                            "(expected 'TYPE NAME [DEFAULT]' or 'TYPE NAME=VALUE')")
        if '=' not in rest:
            field_name, _, default_text = rest.partition(' ')
            default_text = default_text.lstrip()
            type_ = Type(type_text, pkg, where)
            if not FIELD_NAME.match(field_name):
                raise SpecError(f"{where}: '{field_name}' is not a valid field name (pattern {FIELD_NAME.pattern})")
            if any(f.name == field_name for f in msg.fields):
                raise SpecError(f"{where}: field '{field_name}' is defined twice")
            default = parse_default(type_, default_text, where) if default_text else None
            last = Member(type_, field_name, default, False, where)
            msg.fields.append(last)
        else:
            const_name, _, value_text = rest.partition('=')
            const_name = const_name.rstrip()
            value_text = value_text.lstrip()
            if type_text not in PRIMITIVE_TO_IDL:
                raise SpecError(f"{where}: constant type '{type_text}' must be a primitive type")
            if not CONSTANT_NAME.match(const_name):
                raise SpecError(f"{where}: '{const_name}' is not a valid constant name "
                                f"(pattern {CONSTANT_NAME.pattern})")
            if any(c.name == const_name for c in msg.constants):
                raise SpecError(f"{where}: constant '{const_name}' is defined twice")
            type_ = Type(type_text, pkg, where)
            last = Member(type_, const_name, parse_primitive_value(type_text, None, value_text, where), True, where)
            msg.constants.append(last)
        last.comment += current_comments
        current_comments = []
    process_comments(msg)
    for item in msg.fields + msg.constants:
        process_comments(item)
    return msg


def string_literal(text):
    """rosidl_adapter's string_to_idl_string_literal()."""
    text = text.encode().decode('unicode_escape').replace('"', r'\"')
    return f'"{text}"'


def literal(idl_type, value):
    """rosidl_adapter's to_idl_literal()."""
    if idl_type.endswith(']') or idl_type.startswith('sequence<'):
        content = repr(tuple(value)).replace('\\', r'\\').replace('"', r'\"')
        return f'"{content}"'
    if idl_type == 'boolean':
        return 'TRUE' if value else 'FALSE'
    if idl_type.startswith(('string', 'wstring')):
        return string_literal(value)
    return str(value)


def type_identifier(idl_type):
    return idl_type.replace('::', '__').replace('<', '__').replace('>', '').replace('[', '__').replace(']', '')


def verbatim(comment, indent, out, drop, constant=False):
    """@verbatim (language="comment", text=...) laid out as struct.idl.em writes it: one
    string literal per line for a struct or field; for a constant the template's line
    continuations put all literals on one line."""
    if not comment:
        return
    literals = [string_literal(line) + (' "\\n"' if i < len(comment) - 1 else '') for i, line in enumerate(comment)]
    text = [f'{indent}@verbatim (language="comment", text=']
    if constant:
        text.append(f'{indent}  ' + f'{indent}  '.join(literals) + ')')
    else:
        text += [f'{indent}  {lit}' for lit in literals]
        text[-1] += ')'
    emit(text, out, drop)


def emit(lines, out, drop):
    if not drop:
        out += lines


def struct_lines(msg, for_fastddsgen):
    """struct.idl.em: typedefs, the _Constants module, the struct."""
    out = []
    typedefs = {}
    for field in msg.fields:
        if not field.type.is_fixed_size_array():
            continue
        idl_type = field.type.idl()
        base = idl_type.split('[', 1)[0]
        base_id = base.replace('::', '__')
        if base_id != base:
            typedefs.setdefault(base_id, base)
        typedefs.setdefault(f'{type_identifier(idl_type)}[{field.type.array_size}]', base_id)
    for name, target in typedefs.items():
        out.append(f'    typedef {target} {name};')
    if msg.constants:
        out.append(f'    module {msg.name}_Constants {{')
        for c in msg.constants:
            verbatim(c.comment, '      ', out, for_fastddsgen, constant=True)
            idl_type = c.type.idl()
            out.append(f'      const {idl_type} {c.name} = {literal(idl_type, c.value)};')
        out.append('    };')
    verbatim(msg.comment, '    ', out, for_fastddsgen)
    out.append(f'    struct {msg.name} {{')
    if not msg.fields:
        out.append('      uint8 structure_needs_at_least_one_member;')
    for i, field in enumerate(msg.fields):
        if i > 0:
            out.append('')
        verbatim(field.comment, '      ', out, for_fastddsgen)
        idl_type = field.type.idl()
        if field.value is not None and field.type.is_array and for_fastddsgen:
            raise SpecError(f"{field.where}: default value of array field '{field.name}': fastddsgen 2.3.0 "
                            "cannot initialise arrays or sequences from @default (the project build)")
        if field.value is not None:
            out.append(f'      @default (value={literal(idl_type, field.value)})')
        if field.unit is not None:
            emit([f'      @unit (value={string_literal(field.unit)})'], out, for_fastddsgen)
        if field.type.is_fixed_size_array():
            idl_type = type_identifier(idl_type)
        out.append(f'      {idl_type} {field.name};')
    out.append('    };')
    return out


def convert(pkg, path, for_fastddsgen=False):
    """The .idl text for one .msg or .srv file (rosidl_adapter's, or the fastddsgen variant)."""
    if not PACKAGE_NAME.match(pkg):
        raise SpecError(f"{path}: '{pkg}' is not a valid package name")
    stem, ext = os.path.splitext(os.path.basename(path))
    if ext not in ('.msg', '.srv'):
        raise SpecError(f'{path}: expected a .msg or .srv file')
    if not MESSAGE_NAME.match(stem):
        raise SpecError(f"{path}: '{stem}' is not a valid interface name (pattern {MESSAGE_NAME.pattern})")
    with open(path, encoding='utf-8') as f:
        lines = f.read().splitlines()
    kind = ext[1:]
    if kind == 'msg':
        parts = [(stem, lines, 1)]
    else:
        seps = [i for i, line in enumerate(lines) if line == '---']  # exact, as rosidl's parse_service_string
        if len(seps) != 1:
            where = f'{path}:{seps[1] + 1}' if seps else path
            raise SpecError(f"{where}: a .srv needs exactly one '---' line between request and response, "
                            f'found {len(seps)}')
        s = seps[0]
        parts = [(stem + '_Request', lines[:s], 1), (stem + '_Response', lines[s + 1:], s + 2)]
    messages = [parse_message(pkg, name, body, path, first) for name, body, first in parts]
    includes = sorted({f.type.include() for m in messages for f in m.fields if f.type.include()})
    rel = f'{pkg}/{kind}/{stem}{ext}'
    out = [f'// generated from rosidl_adapter/resource/{kind}.idl.em', f'// with input from {rel}',
           '// generated code does not contain a copyright notice', '']
    out += [f'#include "{inc}"' for inc in includes]
    out += ['', f'module {pkg} {{', f'  module {kind} {{']
    for m in messages:
        out += struct_lines(m, for_fastddsgen)
    out += ['  };', '};']
    return '\n'.join(out) + '\n'


def main(argv):
    ap = argparse.ArgumentParser(description='Convert a ROS 2 .msg/.srv file to .idl as rosidl_adapter does.')
    ap.add_argument('--fastddsgen', action='store_true',
                    help='no @verbatim/@unit, no array defaults: what fastddsgen 2.3.0 compiles')
    ap.add_argument('package', help='ROS 2 package name, e.g. ironflight_msgs')
    ap.add_argument('input', help='the .msg or .srv file')
    ap.add_argument('output', help='the .idl file to write (parent directories are created)')
    args = ap.parse_args(argv)
    try:
        text = convert(args.package, args.input, args.fastddsgen)
    except SpecError as e:
        print(f'error: {e}', file=sys.stderr)
        return 1
    except OSError as e:
        print(f'error: {args.input}: {e.strerror}', file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    try:
        with open(args.output, encoding='utf-8') as f:
            if f.read() == text:
                return 0
    except OSError:
        pass
    with open(args.output, 'w', encoding='utf-8') as f:
        f.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
