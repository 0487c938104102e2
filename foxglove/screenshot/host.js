// Mounts Foxglove Studio 1.48 (the UMD bundle of npm @foxglove/studio-base, which puts its
// exports on window) the way Studio's own studio-web entry did in v1.48: <App> with data
// source factories, an app configuration, a layout storage and extension loaders. The two
// storage interfaces are implemented in memory (nothing persists between page loads), which
// is all a one-shot screenshot needs.
//
// The layout: /layout.json is foxglove/ssm.json as the repo ships it, in the layout document
// format that foxglove-sdk's layout classes write for the current Foxglove app
// ({"version": 1, "content": split tree}). Studio 1.48 predates that container and stores
// {configById, layout: react-mosaic tree}; studio148LayoutData() translates the container
// only: each panel keeps its panelType and its config object unchanged, its title goes to
// Studio's panel-title key, and each n-way split becomes nested two-way mosaic splits with
// the same proportions.
/* global App, AppSetting, initI18n, McapLocalDataSourceFactory, RemoteDataSourceFactory */
"use strict";

const PANEL_TITLE_CONFIG_KEY = "foxglovePanelTitle"; // Studio 1.48 src/util/layout.js

/** Translate a foxglove-sdk layout document into Studio 1.48 LayoutData. */
function studio148LayoutData(doc) {
  if (doc == null || doc.version !== 1 || typeof doc.content !== "object") {
    throw new Error('layout: expected a foxglove-sdk layout document {"version": 1, "content": ...}');
  }
  const configById = {};
  const counts = {};
  function panelId(panelType) {
    counts[panelType] = (counts[panelType] ?? 0) + 1;
    return `${panelType}!ssm${counts[panelType]}`;
  }
  function walk(node) {
    if (node.type === "panel") {
      const id = panelId(node.panelType);
      configById[id] = { ...node.config };
      if (node.title) {
        configById[id][PANEL_TITLE_CONFIG_KEY] = node.title;
      }
      return id;
    }
    if (node.type === "split") {
      if (node.direction !== "row" && node.direction !== "column") {
        throw new Error(`layout: split direction ${node.direction} is not row or column`);
      }
      const items = node.items.map((item) => ({ p: item.proportion ?? 1, tree: walk(item.content) }));
      // Fold right: first item against the rest, splitPercentage = its share of the total.
      function fold(rest) {
        if (rest.length === 1) {
          return rest[0].tree;
        }
        const total = rest.reduce((sum, item) => sum + item.p, 0);
        return {
          direction: node.direction,
          first: rest[0].tree,
          second: fold(rest.slice(1)),
          splitPercentage: (100 * rest[0].p) / total,
        };
      }
      return fold(items);
    }
    throw new Error(`layout: node type ${node.type} has no translation to Studio 1.48 (panel, split only)`);
  }
  const layout = walk(doc.content);
  return { configById, layout, globalVariables: {}, userNodes: {}, playbackConfig: { speed: 1 } };
}

/** IAppConfiguration (src/context/AppConfigurationContext.d.ts) in memory. */
class MemoryAppConfiguration {
  constructor(values) {
    this.values = new Map(Object.entries(values));
    this.listeners = new Map();
  }
  get(key) {
    return this.values.get(key);
  }
  async set(key, value) {
    this.values.set(key, value);
    for (const cb of this.listeners.get(key) ?? []) {
      cb(value);
    }
  }
  addChangeListener(key, cb) {
    if (!this.listeners.has(key)) {
      this.listeners.set(key, new Set());
    }
    this.listeners.get(key).add(cb);
  }
  removeChangeListener(key, cb) {
    this.listeners.get(key)?.delete(cb);
  }
}

/** ILayoutStorage (src/services/ILayoutStorage.d.ts) in memory, keyed by namespace. */
class MemoryLayoutStorage {
  constructor() {
    this.byNamespace = new Map();
  }
  ns(namespace) {
    if (!this.byNamespace.has(namespace)) {
      this.byNamespace.set(namespace, new Map());
    }
    return this.byNamespace.get(namespace);
  }
  async list(namespace) {
    return [...this.ns(namespace).values()];
  }
  async get(namespace, id) {
    return this.ns(namespace).get(id);
  }
  async put(namespace, layout) {
    this.ns(namespace).set(layout.id, layout);
    return layout;
  }
  async delete(namespace, id) {
    this.ns(namespace).delete(id);
  }
  async importLayouts({ fromNamespace, toNamespace }) {
    for (const layout of await this.list(fromNamespace)) {
      await this.put(toNamespace, layout);
    }
  }
}

async function main() {
  await initI18n(); // as studio-web's entry did before rendering <App>
  const params = new URL(window.location.href).searchParams;
  const layoutId = params.get("layoutId") ?? "ssm";
  const doc = await (await fetch("/layout.json")).json();
  const data = studio148LayoutData(doc);
  const layoutStorage = new MemoryLayoutStorage();
  // LayoutManager.LOCAL_STORAGE_NAMESPACE in Studio 1.48 is "local".
  await layoutStorage.put("local", {
    id: layoutId,
    name: "ssm (foxglove/ssm.json)",
    permission: "CREATOR_WRITE",
    baseline: { data, savedAt: new Date().toISOString() },
    working: undefined,
    syncInfo: undefined,
  });
  const appConfiguration = new MemoryAppConfiguration({
    // Settings -> Experimental features -> "New Image panel": registers panel type "Image"
    // (the 3D renderer's image mode, config imageMode.imageTopic), which the layout uses.
    [AppSetting.ENABLE_NEW_IMAGE_PANEL]: true,
    // Time as seconds: the bags' log time is sim time from 0.
    [AppSetting.TIME_FORMAT]: "SEC",
    [AppSetting.TIMEZONE]: "UTC",
    [AppSetting.COLOR_SCHEME]: "light",
    [AppSetting.TELEMETRY_ENABLED]: false,
    [AppSetting.CRASH_REPORTING_ENABLED]: false,
    [AppSetting.UPDATES_ENABLED]: false,
    [AppSetting.HIDE_SIGN_IN_PROMPT]: true,
    [AppSetting.SHOW_OPEN_DIALOG_ON_STARTUP]: false,
    [AppSetting.LANGUAGE]: "en",
  });
  const dataSources = [new McapLocalDataSourceFactory(), new RemoteDataSourceFactory()];
  const element = React.createElement(App, {
    deepLinks: [window.location.href],
    appConfiguration,
    dataSources,
    layoutStorage,
    extensionLoaders: [],
    enableGlobalCss: true,
  });
  ReactDOM.render(element, document.getElementById("root"));
  window.ssmHostReady = true;
}

main().catch((err) => {
  window.ssmHostError = String(err && err.stack ? err.stack : err);
  document.getElementById("root").textContent = window.ssmHostError;
});
