// What the browser tests share: a live ikd on ephemeral loopback ports and
// Debian's Chromium (headless, no sandbox, no background networking) driven
// by playwright-core, with every request but those to that ikd aborted.
import { spawn } from "node:child_process";
import { existsSync } from "node:fs";

export const CHROMIUM = process.env.IK_CHROMIUM || "/usr/bin/chromium";

// Exits 77 (skipped, with the reason) when there is no Chromium.
export function requireChromium(what) {
  if (!existsSync(CHROMIUM)) {
    console.log(`SKIP: no Chromium at ${CHROMIUM} (apt-get install chromium, ` +
                `or set IK_CHROMIUM); ${what} did not run`);
    process.exit(77);
  }
}

// Starts `ikd` on 127.0.0.1:0 (gRPC and HTTP, no /metrics) and resolves with
// {child, grpc, http} once it logs its addresses (20 s at most).
export function startIkd(ikd) {
  const child = spawn(ikd, ["--listen", "127.0.0.1:0", "--metrics-listen", "",
                            "--http-listen", "127.0.0.1:0"],
                      { stdio: ["ignore", "ignore", "pipe"] });
  let stderr = "";
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`ikd did not start:\n${stderr}`)),
                             20000);
    child.stderr.on("data", (chunk) => {
      stderr += chunk;
      const match = /ikd listening grpc=(\S+) .* http=(\S+)/.exec(stderr);
      if (match) {
        clearTimeout(timer);
        resolve({ child, grpc: match[1], http: match[2] });
      }
    });
    child.on("exit", (code) => reject(new Error(`ikd exited ${code}:\n${stderr}`)));
  });
}

// Chromium headless. WebGL (the rig page) runs on SwiftShader, the software
// renderer, which Chromium enables only when asked.
export async function launchChromium() {
  const { chromium } = await import("playwright-core");
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ["--no-sandbox", "--disable-background-networking",
           "--disable-component-update", "--disable-default-apps",
           "--disable-sync", "--no-first-run", "--disable-domain-reliability",
           "--disable-breakpad", "--use-angle=swiftshader",
           "--enable-unsafe-swiftshader"],
  });
}

// Lets the page reach only `http` (host:port), the ikd under test.
export async function onlyLoopbackIkd(page, http) {
  await page.route("**/*", (route) =>
    route.request().url().startsWith(`http://${http}/`) ? route.continue()
                                                        : route.abort());
}
