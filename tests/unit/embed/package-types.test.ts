// The npm package's hand-written declarations (packages/dance-anyway/dance-anyway.d.ts)
// against the element they describe (web/embed/package-entry.ts and what it exports):
// the TypeScript compiler reads both, and every exported name, public member, event and
// detail field must match in name and type.
import { describe, expect, it } from 'vitest';
import path from 'node:path';
import ts from 'typescript';
import { repoRoot } from '../../helpers/browser.ts';

const SOURCE = path.join(repoRoot, 'web/embed/package-entry.ts');
const DECLARED = path.join(repoRoot, 'packages/dance-anyway/dance-anyway.d.ts');

/** The public surface of one module, as names → type text. */
interface Surface {
  readonly values: string[];
  readonly types: string[];
  readonly members: Record<string, string>;
  readonly statics: Record<string, string>;
  readonly shapes: Record<string, Record<string, string>>;
  readonly unions: Record<string, string[]>;
}

function surfaceOf(file: string): Surface {
  const options: ts.CompilerOptions = { strict: true, noEmit: true, target: ts.ScriptTarget.ES2022, module: ts.ModuleKind.ESNext, moduleResolution: ts.ModuleResolutionKind.Bundler, allowImportingTsExtensions: true, lib: ['lib.es2022.d.ts', 'lib.dom.d.ts'], types: ['vite/client'], skipLibCheck: true };
  const program = ts.createProgram([file], options);
  const diagnostics = ts.getPreEmitDiagnostics(program).filter((d) => d.file?.fileName === file);
  expect(diagnostics.map((d) => ts.flattenDiagnosticMessageText(d.messageText, '\n'))).toEqual([]);
  const checker = program.getTypeChecker();
  const source = program.getSourceFile(file);
  const moduleSymbol = source && checker.getSymbolAtLocation(source);
  if (!moduleSymbol) throw new Error(`${file}: no module symbol`);
  const exports = new Map(checker.getExportsOfModule(moduleSymbol).map((s) => [s.name, s.flags & ts.SymbolFlags.Alias ? checker.getAliasedSymbol(s) : s]));
  const plain = (type: ts.Type): string => checker.typeToString(type, undefined, ts.TypeFormatFlags.NoTruncation);
  // Unions sorted and arrays spelled out: an alias and its expansion read the same.
  const union = (type: ts.Type): string => (type.isUnion() ? type.types.map(plain).sort().join(' | ') : plain(type));
  const text = (type: ts.Type): string => {
    if (!checker.isArrayType(type)) return union(type);
    const [item] = checker.getTypeArguments(type as ts.TypeReference);
    return `${type.symbol.name}<${item ? union(item) : '?'}>`;
  };
  const own = (type: ts.Type, owner: string): Record<string, string> => {
    const out: Record<string, string> = {};
    for (const property of checker.getPropertiesOfType(type)) {
      const declarations = property.declarations ?? [];
      const mine = declarations.some((d) => (ts.isClassLike(d.parent) || ts.isInterfaceDeclaration(d.parent)) && d.parent.name?.text === owner);
      const hidden = declarations.some((d) => ts.getCombinedModifierFlags(d) & (ts.ModifierFlags.Private | ts.ModifierFlags.Protected));
      if (mine && !hidden && declarations[0]) out[property.name] = text(checker.getTypeOfSymbolAtLocation(property, declarations[0]));
    }
    return out;
  };
  const declaredType = (name: string): ts.Type => {
    const symbol = exports.get(name);
    if (!symbol) throw new Error(`${file} does not export ${name}`);
    return checker.getDeclaredTypeOfSymbol(symbol);
  };
  const element = exports.get('DanceAnywayElement');
  if (!element?.valueDeclaration) throw new Error(`${file}: DanceAnywayElement is not a class`);
  const shapes: Record<string, Record<string, string>> = {};
  for (const name of ['DanceAnywayEventMap', 'DanceProgressDetail', 'DanceReadyDetail', 'DanceErrorDetail', 'DrawnPose']) shapes[name] = own(declaredType(name), name);
  const unions: Record<string, string[]> = {};
  for (const name of ['DanceReadyState', 'WidgetStage', 'WidgetAttribute']) {
    const type = declaredType(name);
    unions[name] = (type.isUnion() ? type.types : [type]).map(plain).sort();
  }
  const all = [...exports.entries()];
  return {
    values: all.filter(([, s]) => s.flags & ts.SymbolFlags.Value).map(([n]) => n).sort(),
    types: all.filter(([, s]) => s.flags & ts.SymbolFlags.Type).map(([n]) => n).sort(),
    members: own(checker.getDeclaredTypeOfSymbol(element), 'DanceAnywayElement'),
    statics: own(checker.getTypeOfSymbolAtLocation(element, element.valueDeclaration), 'DanceAnywayElement'),
    shapes,
    unions,
  };
}

describe('the npm package declarations', () => {
  const source = surfaceOf(SOURCE);
  const declared = surfaceOf(DECLARED);

  it('declare every value and type the entry exports (and the attributes interface besides)', () => {
    expect(declared.values).toEqual(source.values);
    expect(declared.types).toEqual([...source.types, 'DanceAnywayAttributes'].sort());
    expect(source.values).toEqual(['DanceAnywayElement', 'defineDanceAnyway']);
  });

  it("give the element's public members, statics, events and details the element's own types", () => {
    expect(Object.keys(source.members)).toEqual(expect.arrayContaining(['currentTime', 'pose']));
    expect(declared.members).toEqual(source.members);
    expect(declared.statics).toEqual(source.statics);
    expect(declared.shapes).toEqual(source.shapes);
    expect(declared.unions).toEqual(source.unions);
    expect(declared.unions.WidgetAttribute).toEqual(['"autoplay"', '"character"', '"controls"', '"edits"', '"listen"', '"models"', '"seed"', '"src"']);
  });
});
