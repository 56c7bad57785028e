// eslint for the editor's modules (.ci/editor_check runs it): no undeclared or unused
// names, no shadowed state, strict equality. Self-contained: no shared config is fetched.
const browser = Object.fromEntries(
  ["window", "document", "location", "localStorage", "WebSocket", "Blob", "URL", "Event",
   "DragEvent", "DataTransfer", "TextDecoder", "DataView", "Uint8Array", "setTimeout",
   "clearTimeout", "setInterval", "clearInterval", "requestAnimationFrame", "performance",
   "console", "navigator"].map((name) => [name, "readonly"]),
);

export default [
  {
    files: ["**/*.js"],
    languageOptions: { ecmaVersion: 2024, sourceType: "module", globals: browser },
    linterOptions: { reportUnusedDisableDirectives: "error" },
    rules: {
      "no-undef": "error",
      "no-unused-vars": ["error", { varsIgnorePattern: "^_", argsIgnorePattern: "^_", caughtErrors: "none" }],
      "no-shadow": "error",
      "no-redeclare": "error",
      "no-dupe-keys": "error",
      "no-unreachable": "error",
      "no-var": "error",
      "prefer-const": "error",
      "eqeqeq": "error",
      "no-implicit-globals": "error",
    },
  },
];
