"""Layout of an .idl file as the wire sees it: structs with their fields in order
(name, type with array sizes and bounds, typedefs resolved) and constants with their
types and values. Comments and annotations are dropped. Covers the subset of IDL 4
that rosidl_adapter writes and the project's .idl files use."""

import re

TOKEN = re.compile(r'\s+|//[^\n]*|/\*.*?\*/|#[^\n]*|"(?:[^"\\]|\\.)*"|::|[A-Za-z_][A-Za-z0-9_]*|-?[0-9][0-9.eE+-]*|.',
                   re.S)


def tokenize(text):
    return [t for t in TOKEN.findall(text) if t.strip() and not t.startswith(('//', '/*', '#'))]


class Parser:
    def __init__(self, text, path):
        self.tokens = tokenize(text)
        self.pos = 0
        self.path = path
        self.typedefs = {}
        self.layout = []

    def peek(self):
        return self.tokens[self.pos] if self.pos < len(self.tokens) else ''

    def next(self):
        if self.pos >= len(self.tokens):
            raise ValueError(f'{self.path}: unexpected end of file')
        self.pos += 1
        return self.tokens[self.pos - 1]

    def expect(self, token):
        got = self.next()
        if got != token:
            raise ValueError(f"{self.path}: expected '{token}', got '{got}'")

    def skip_annotations(self):
        while self.peek() == '@':
            self.next()
            self.next()
            if self.peek() == '(':
                depth = 0
                while True:
                    t = self.next()
                    depth += t == '('
                    depth -= t == ')'
                    if depth == 0:
                        break

    def type_spec(self, scope):
        t = self.next()
        while self.peek() == '::':
            t += self.next() + self.next()
        if t == 'sequence':
            self.expect('<')
            element = self.type_spec(scope)
            bound = ''
            if self.peek() == ',':
                self.next()
                bound = ', ' + self.next()
            self.expect('>')
            return f'sequence<{element}{bound}>'
        if t in ('string', 'wstring') and self.peek() == '<':
            self.next()
            bound = self.next()
            self.expect('>')
            return f'{t}<{bound}>'
        for k in range(len(scope), -1, -1):
            candidate = '::'.join(scope[:k] + [t])
            if candidate in self.typedefs:
                return self.typedefs[candidate]
        return t

    def dims(self):
        out = ''
        while self.peek() == '[':
            self.next()
            out += '[' + self.next() + ']'
            self.expect(']')
        return out

    def body(self, scope):
        while self.pos < len(self.tokens) and self.peek() != '}':
            self.skip_annotations()
            kw = self.next()
            if kw == 'module':
                scope.append(self.next())
                self.expect('{')
                self.body(scope)
                self.expect('}')
                self.expect(';')
                scope.pop()
            elif kw == 'typedef':
                target = self.type_spec(scope)
                name = self.next()
                self.typedefs['::'.join(scope + [name])] = target + self.dims()
                self.expect(';')
            elif kw == 'const':
                type_ = self.type_spec(scope)
                name = self.next()
                self.expect('=')
                value = []
                while self.peek() != ';':
                    value.append(self.next())
                self.expect(';')
                self.layout.append(f"const {'::'.join(scope + [name])} {type_} = {' '.join(value)}")
            elif kw == 'struct':
                name = '::'.join(scope + [self.next()])
                self.expect('{')
                while self.peek() != '}':
                    self.skip_annotations()
                    type_ = self.type_spec(scope)
                    field = self.next()
                    self.layout.append(f'field {name}.{field} {type_}{self.dims()}')
                    self.expect(';')
                self.expect('}')
                self.expect(';')
            else:
                raise ValueError(f"{self.path}: unexpected '{kw}'")


def layout(text, path='<idl>'):
    """The layout lines of one .idl text, in file order."""
    p = Parser(text, path)
    p.body([])
    if p.pos != len(p.tokens):
        raise ValueError(f"{path}: unexpected '{p.peek()}'")
    return p.layout
