-- A real client of `terminus lsp`: neovim's own LSP client (neovim 0.7, Debian 12), headless.
-- Opens TERMINUS_DIAGRAM, waits for the server's diagnostics, hovers at TERMINUS_HOVER
-- ("line:character", 0-based) and writes what it saw to TERMINUS_RESULT, one fact a line.
local cli = os.getenv("TERMINUS_CLI")
local file = os.getenv("TERMINUS_DIAGRAM")
local result_path = os.getenv("TERMINUS_RESULT")
local hover_line, hover_character = os.getenv("TERMINUS_HOVER"):match("(%d+):(%d+)")
local out = assert(io.open(result_path, "w"))

local function finish(code)
  out:close()
  vim.cmd(code == 0 and "qall!" or "cquit " .. code)
end

vim.cmd("edit " .. vim.fn.fnameescape(file))
local buf = vim.api.nvim_get_current_buf()
local client_id = vim.lsp.start_client({ cmd = { cli, "lsp" }, name = "terminus", root_dir = vim.fn.fnamemodify(file, ":h") })
if not client_id then
  out:write("error: the server did not start\n")
  return finish(2)
end
vim.lsp.buf_attach_client(buf, client_id)

if not vim.wait(20000, function() return #vim.diagnostic.get(buf) > 0 end, 20) then
  out:write("error: no diagnostics within 20 s\n")
  return finish(3)
end
for _, d in ipairs(vim.diagnostic.get(buf)) do
  out:write(string.format("diagnostic %d:%d-%d:%d severity=%d %s\n", d.lnum, d.col, d.end_lnum, d.end_col, d.severity, d.message))
end

local answers = vim.lsp.buf_request_sync(buf, "textDocument/hover", {
  textDocument = { uri = vim.uri_from_bufnr(buf) },
  position = { line = tonumber(hover_line), character = tonumber(hover_character) },
}, 20000)
for _, answer in pairs(answers or {}) do
  if answer.result and answer.result.contents then
    out:write("hover " .. answer.result.contents.value:gsub("\n", " | ") .. "\n")
  elseif answer.err then
    out:write("error: hover: " .. vim.inspect(answer.err) .. "\n")
  end
end

vim.lsp.stop_client(client_id)
vim.wait(5000, function() return vim.lsp.client_is_stopped(client_id) end, 20)
out:write("stopped " .. tostring(vim.lsp.client_is_stopped(client_id)) .. "\n")
finish(0)
