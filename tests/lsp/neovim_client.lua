-- A real client of `terminus lsp`: neovim's own LSP client (neovim 0.7, Debian 12), headless,
-- set up by TERMINUS_CONFIG (docs/EDITORS.md's settings for neovim 0.7, extracted by the test).
-- Opens TERMINUS_DIAGRAM, waits for the server's diagnostics, hovers at TERMINUS_HOVER
-- ("line:character", 0-based) and writes what it saw to TERMINUS_RESULT, one fact a line.
local file = os.getenv("TERMINUS_DIAGRAM")
local hover_line, hover_character = os.getenv("TERMINUS_HOVER"):match("(%d+):(%d+)")
local out = assert(io.open(os.getenv("TERMINUS_RESULT"), "w"))

local function finish(code)
  out:close()
  vim.cmd(code == 0 and "qall!" or "cquit " .. code)
end

vim.cmd("luafile " .. vim.fn.fnameescape(os.getenv("TERMINUS_CONFIG")))
vim.cmd("edit " .. vim.fn.fnameescape(file))
local buf = vim.api.nvim_get_current_buf()
out:write("filetype " .. vim.bo[buf].filetype .. "\n")
-- a client shows in the buffer's list once the server has answered `initialize`
vim.wait(20000, function() return next(vim.lsp.buf_get_clients(buf)) ~= nil end, 20)
local client_id = next(vim.lsp.buf_get_clients(buf))
if not client_id then
  out:write("error: no client attached to the buffer\n")
  return finish(2)
end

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
